"""The MuJoCo-simulated NAO as a ROS 2 node. Knows topics, never the controller."""
