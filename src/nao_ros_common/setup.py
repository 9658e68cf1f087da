from setuptools import find_packages, setup

PACKAGE = "nao_ros_common"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["loopback_only.xml"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="nao_mpc_ros maintainers",
    maintainer_email="maintainers@nao-mpc.dev",
    description=(
        "ROS 2 helpers shared by the NAO stack's nodes: parameter schemas, QoS, message "
        "conversions, node runner."
    ),
    license="BSD-3-Clause",
    entry_points={
        "console_scripts": [

        ],
    },
)
