from setuptools import find_packages, setup

PACKAGE = "nao_sim_bridge"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="nao_mpc_ros maintainers",
    maintainer_email="maintainers@nao-mpc.dev",
    description=(
        "MuJoCo-simulated NAO as a ROS 2 node: sensors, clock, low-level torque and "
        "position control, lockstep pacing."
    ),
    license="BSD-3-Clause",
    entry_points={
        "console_scripts": [
            "mujoco_sim = nao_sim_bridge.mujoco_sim_node:main"
        ],
    },
)
