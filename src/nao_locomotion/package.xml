<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>nao_locomotion</name>
  <version>0.1.0</version>
  <description>ROS-free core of the NAO walking stack: model, dynamics, centroidal MPC, gait, estimator, MuJoCo simulation.</description>
  <maintainer email="maintainers@nao-mpc.dev">nao_mpc_ros maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>pinocchio</exec_depend>
  <exec_depend>casadi</exec_depend>
  <exec_depend>mujoco</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
