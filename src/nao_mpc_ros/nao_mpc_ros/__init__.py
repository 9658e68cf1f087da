"""ROS 2 nodes of the NAO centroidal-MPC walking stack (thin adapters over nao_locomotion)."""
