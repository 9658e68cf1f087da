from setuptools import find_packages, setup

PACKAGE = "nao_locomotion"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    package_data={"nao_locomotion.model": ["nao.urdf"]},
    include_package_data=True,
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="nao_mpc_ros maintainers",
    maintainer_email="maintainers@nao-mpc.dev",
    description=(
        "ROS-free core of the NAO walking stack: model, dynamics, centroidal MPC, gait, "
        "estimator, MuJoCo simulation."
    ),
    license="BSD-3-Clause",
    entry_points={
        "console_scripts": [

        ],
    },
)
