"""ROS-free core of the NAO walking stack.

Subpackages: ``model`` (the NAO description and its pinocchio model), ``sim`` (MuJoCo
simulation and low-level control), ``mpc`` (centroidal model-predictive control),
``gait`` (contact scheduling), ``estimation`` (state estimation) and ``bag``
(rosbag2-compatible MCAP files). Nothing here imports rclpy.
"""
