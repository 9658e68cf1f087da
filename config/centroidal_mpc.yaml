# Centroidal MPC node: tick and safety timing, then the MPC problem (docs/mpc.md).
# Mirrors the node schema defaults; ranges are checked at start.
centroidal_mpc:
  ros__parameters:
    # MPC tick period on the clock in use [s]
    control_period: 0.02
    # no estimate for this long (clock in use) commands the standing pose [s]
    estimate_timeout: 0.1
    # joint states older than this at a tick command the standing pose [s]
    joint_state_timeout: 0.05
    # a schedule older than this at a tick is replaced by standing [s]
    schedule_timeout: 0.1
    # a filtered command older than this at a tick is replaced by zero [s]
    command_timeout: 0.5
    # how long a tick waits for the joint states and schedule of its own time [s (wall)]
    input_wait: 0.05
    # estimated torso tilt beyond which the robot is taken as fallen [rad]
    fall_tilt: 0.8
    # plan from the state predicted over the expected solve time (real-time runs; off in lockstep, where the simulator waits for the plan)
    compensate_latency: false
    # centroidal MPC horizon
    horizon: 25
    # centroidal MPC dt [s]
    dt: 0.02
    # centroidal MPC joints
    joints: ['LHipYawPitch', 'LHipRoll', 'LHipPitch', 'LKneePitch', 'LAnklePitch', 'LAnkleRoll', 'RHipYawPitch', 'RHipRoll', 'RHipPitch', 'RKneePitch', 'RAnklePitch', 'RAnkleRoll']
    # centroidal MPC friction
    friction: 0.5
    # centroidal MPC friction_edges
    friction_edges: 3
    # centroidal MPC semi_implicit
    semi_implicit: false
    # centroidal MPC swing_z_gain
    swing_z_gain: 20.0
    # centroidal MPC w_linear_momentum
    w_linear_momentum: 10.0
    # centroidal MPC w_angular_momentum
    w_angular_momentum: 100.0
    # centroidal MPC w_com_xy
    w_com_xy: 200.0
    # centroidal MPC w_base_height
    w_base_height: 200.0
    # centroidal MPC w_base_orientation
    w_base_orientation: 200.0
    # centroidal MPC w_joint
    w_joint: 5.0
    # centroidal MPC w_hip_coupling
    w_hip_coupling: 10000.0
    # centroidal MPC w_joint_velocity
    w_joint_velocity: 0.01
    # centroidal MPC w_force
    w_force: 0.001
    # centroidal MPC w_foothold
    w_foothold: 10000.0
    # centroidal MPC w_foot_yaw
    w_foot_yaw: 100.0
    # centroidal MPC terminal_factor
    terminal_factor: 10.0
    # centroidal MPC foothold_window
    foothold_window: 0.6
    # centroidal MPC stance_width
    stance_width: 0.1
    # centroidal MPC capture_gain
    capture_gain: 1.0
    # centroidal MPC com_reference_slack
    com_reference_slack: 0.03
    # planned joint speeds stay within this fraction of the URDF limits
    joint_velocity_fraction: 1.0
    # centroidal MPC qp_max_iter
    qp_max_iter: 50
    # centroidal MPC qp_tol
    qp_tol: 1.0e-06
    # centroidal MPC bound_inf
    bound_inf: 10000.0
    # centroidal MPC qp_solver
    qp_solver: eliminated
    # centroidal MPC qp_mode
    qp_mode: balance
