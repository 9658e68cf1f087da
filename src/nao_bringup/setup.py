from glob import glob

from setuptools import find_packages, setup

PACKAGE = "nao_bringup"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["two_hosts_fastdds.xml"]},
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
    description=(
        "Running the NAO stack: bringup (one supervised process per node), the launch file "
        "and its per-pacing policy, keyboard teleop, the scenario driver."
    ),
    license="BSD-3-Clause",
    entry_points={
        "console_scripts": [
            "bringup = nao_bringup.bringup:main",
            "teleop_keyboard = nao_bringup.teleop_keyboard:main",
            "scenario_driver = nao_bringup.scenario_driver:main",
            "two_hosts = nao_bringup.two_hosts:main",
            "cmd_vel_publisher = nao_bringup.cmd_vel_publisher:main",
        ],
    },
)
