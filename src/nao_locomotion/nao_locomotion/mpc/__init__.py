"""Centroidal MPC of the spec: symbolic model, OCP and real-time solver (ROS-free)."""
