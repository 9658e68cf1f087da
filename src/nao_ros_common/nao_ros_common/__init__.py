"""ROS 2 helpers shared by the NAO stack's nodes (the core stays ROS-free)."""
