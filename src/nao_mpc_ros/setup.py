from glob import glob

from setuptools import find_packages, setup

PACKAGE = "nao_mpc_ros"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
        ("share/" + PACKAGE + "/config", glob("config/*.yaml")),
        ("share/" + PACKAGE + "/launch", glob("launch/*.py")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="nao_mpc_ros maintainers",
    maintainer_email="maintainers@nao-mpc.dev",
    description="ROS 2 nodes of the NAO centroidal-MPC walking stack: estimator, gait scheduler, MPC, teleop, recorder, player, report, bringup.",
    license="BSD-3-Clause",
    entry_points={
        "console_scripts": [
            "bringup = nao_mpc_ros.bringup:main"
        ],
    },
)
