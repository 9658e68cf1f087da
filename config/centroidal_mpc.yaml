# Centroidal MPC node: tick and safety timing, then the MPC problem (docs/mpc.md).
# Mirrors the node schema defaults (MpcTickParams, MpcConfig); ranges are checked at start.
# control_period, horizon_nodes, horizon_dt: config/stack_timing.yaml.
centroidal_mpc:
  ros__parameters:
    # no estimate for this long (clock in use): no command, the robot's fallback acts [s]
    estimate_timeout: 0.1
    # joint states older than this at a tick: no command, the robot's fallback acts [s]
    joint_state_timeout: 0.05
    # a schedule older than this at a tick is replaced by standing [s]
    schedule_timeout: 0.1
    # a filtered command older than this at a tick is replaced by zero [s]
    command_timeout: 0.5
    # how long a tick waits for the joint states and schedule of its own time [s (wall)]
    input_wait: 0.05
    # /mpc/predicted_com and /mpc/markers are published at most this often (clock in use; 0: every tick): building them costs about 3 ms of a tick [s]
    visualization_period: 0.1
    # estimated torso tilt beyond which the robot is taken as fallen [rad]
    fall_tilt: 0.8
    # plan from the state the plans already sent lead to over the measured latency (upper quartile of the clock time from the estimate's stamp to the plan's publication, at most 40 ms), the plan starting there; on for the wall clock, off in lockstep (bringup and the launch file turn it off), where there is none
    compensate_latency: true
    # prepare each tick once the previous plan is sent (the shifted plan linearised and stages 1 … N-1 eliminated, references from the state that plan predicts), so that only the stages the estimate and the schedule change and HPIPM are left when the estimate arrives (docs/mpc.md); on for the wall clock, off in lockstep (bringup turns it off), where the tick takes no time
    real_time_iteration: true
    # joints the MPC moves; the others hold their nominal angle [URDF joint names]
    joints: ['LHipYawPitch', 'LHipRoll', 'LHipPitch', 'LKneePitch', 'LAnklePitch', 'LAnkleRoll', 'RHipYawPitch', 'RHipRoll', 'RHipPitch', 'RKneePitch', 'RAnklePitch', 'RAnkleRoll', 'LShoulderPitch', 'RShoulderPitch']
    # friction coefficient μ of the sole-floor contact [dimensionless]
    friction: 0.5
    # edges of the inner friction pyramid per corner (3: triangle, inscribed μ/2, fewer QP variables; 4: square |F_x|, |F_y| <= μ/√2 F_z) [edges]
    friction_edges: 3
    # integrate q from the velocity of the next momentum h⁺ instead of the spec's explicit Euler step
    semi_implicit: false
    # swing sole height feedback K in v_z + K (z - z_ref) = v_z_ref (0 = the spec's v_z = v_z_ref) [1/s]
    swing_z_gain: 20.0
    # swing sole tilt feedback K_t in ω_x,y = K_t (n × e_z)_x,y, n the sole normal (0 = the spec's ω_x = ω_y = 0, which keeps the lift-off tilt to touchdown) [1/s]
    swing_tilt_gain: 10.0
    # before foothold_window a swing sole's x/y is weighed towards a smooth path from where it is to its foothold at this share of w_foothold's square root, times the step's forward share |dx|/|d|, times 1 - the capture-growth gate's share (none while a detected push is caught; 0 = off: the sole lagged early and landed short, docs/walking.md 'The swing sole's path') [dimensionless]
    swing_path_weight: 0.7
    # swing progress until which the path holds the sole where it lifted off (it rises first: a path moving from lift-off dragged the toe) [dimensionless]
    swing_path_lift: 0.2
    # the path's weight falls linearly to 0 at this sideways command |v_y|, so it acts on forward and turning commands only: walking forward and sideways its sideways pull made 4 of 15 walks fall (0 of 15 without), at 0.05 m/s 2 of 15 in the sideways ramp [m/s]
    swing_path_side_speed: 0.01
    # largest height correction K (z - z_ref) node 0 asks of a swing sole (its measured height; 0.05 left the sole off its reference and landing tilted, docs/mpc.md 'Flat landing') [m/s]
    node0_height_correction: 0.2
    # largest tilt correction K_t |n × e_z| node 0 asks of a swing sole [rad/s]
    node0_tilt_correction: 2.0
    # time constant of the normal of the floor plane (the stance soles' measured normal, through their origins) whose height at the foothold a swing sole's height reference ends at (0, the default: a level floor at z = 0; 0.2 on a sloped floor, docs/walking.md 'The sloped floor') [s]
    floor_time: 0.0
    # weight of the forward and vertical linear momentum (reference heading frame) to m times the command, and of the sideways one on a command without v_y [(kg m/s)^-2]
    w_linear_momentum: 10.0
    # weight of the sideways linear momentum (reference heading frame) to m times the command while walking sideways at lateral_momentum_speed or more (w_linear_momentum at none, linear in between): the CoM's lateral velocity swings about the command every step, and at 10 the plan narrowed the side steps to damp that sway [(kg m/s)^-2]
    w_lateral_momentum: 2.0
    # sideways command |v_y| from which the sideways momentum has w_lateral_momentum [m/s]
    lateral_momentum_speed: 0.05
    # weight of the angular momentum about the CoM to (0, 0, I_zz wz) [(kg m^2/s)^-2]
    w_angular_momentum: 300.0
    # weight of the CoM x/y to its reference path [m^-2]
    w_com_xy: 200.0
    # weight of the base height to its nominal [m^-2]
    w_base_height: 200.0
    # weight of the base orientation to level at the reference heading [rad^-2]
    w_base_orientation: 200.0
    # weight of the joint angles to the standing pose [rad^-2]
    w_joint: 5.0
    # weight of LHipYawPitch - RHipYawPitch (NAO drives both with one motor) [rad^-2]
    w_hip_coupling: 10000.0
    # weight of the leg joint velocities to zero [(rad/s)^-2]
    w_joint_velocity: 0.01
    # weight of the velocities of the arm joints in joints (those not of the legs) to zero on a command without forward speed: standing, pushed and turning on the spot, free arms swung against each other for momentum the body did not follow [(rad/s)^-2]
    w_arm_velocity: 1.0
    # that weight at a forward or backward speed of arm_swing_speed or more (w_arm_velocity at none, linear in between): the arms swing against the legs' yaw momentum [(rad/s)^-2]
    w_arm_velocity_walking: 0.01
    # commanded |vx| from which the arms' velocity has w_arm_velocity_walking [m/s]
    arm_swing_speed: 0.2
    # weight of each corner force to the even split of m g [N^-2]
    w_force: 0.005
    # weight of a swing sole's x/y to its foothold (late swing and touchdown) [m^-2]
    w_foothold: 10000.0
    # weight of a swing sole's yaw to its target [rad^-2]
    w_foot_yaw: 100.0
    # weight of a swing sole's shortfall from being apart from the other sole, sideways or fore and aft, by their outlines' clearance plus sole_clearance_margin (one-sided; 0 = off, the default: 3e4 halved the feet's touching but landed the soles 0.5-0.9° more tilted, docs/walking.md 'The feet touching') [m^-2]
    w_sole_clearance: 0.0
    # margin a swing sole keeps beyond touching the other sole [m]
    sole_clearance_margin: 0.0025
    # terminal cost = this factor times the stage state cost [dimensionless]
    terminal_factor: 10.0
    # swing progress (0 lift-off .. 1 touchdown) from which the foothold cost applies [dimensionless]
    foothold_window: 0.6
    # nominal lateral distance between the sole centres [m]
    stance_width: 0.1
    # capture-point feedback gain of the foothold (1 = full) [dimensionless]
    capture_gain: 1.0
    # share of the CoM's offset from its reference (less its slow mean) that moves the foothold, with capture_gain's velocity part the measured capture point's lead (0 = velocity part only) [dimensionless]
    capture_position_gain: 1.0
    # time constant of the mean of the CoM's offset from its reference that the foothold's position part leaves out (a walk's steady lag; 0: none) [s]
    capture_position_mean_time: 1.0
    # lateral band of the foothold's position part per m/s of sideways command, within which it does not act (a sideways walk's sway) [s]
    capture_position_sway_time: 0.2
    # share of the capture-point error's growth e (e^{ω t_td} - 1) until the next touchdown added to its foothold (0 = off, 1 = the linear pendulum's) [dimensionless]
    capture_growth_gain: 1.0
    # per heading axis, the part of the capture-point error (from its mean) that does not grow the foothold: unpushed sway and noise [m]
    capture_growth_deadband: 0.02
    # upper bound of the growth factor e^{ω t_td} [dimensionless]
    capture_growth_max: 10.0
    # time constant of the capture-point error's mean (the walk's lag behind its reference) [s]
    capture_growth_bias_time: 1.0
    # the lateral capture_growth_deadband widens by this times the sideways command |v_y| (the side-stepping sway) [s]
    capture_growth_sway_time: 0.2
    # a push is detected when the counted capture-point error (beyond the deadband) stays at least this for capture_growth_onset; only then does the growth act [m]
    capture_growth_trigger: 0.04
    # how long the counted error stays at or above capture_growth_trigger to be a push (not a one-tick velocity spike) [s]
    capture_growth_onset: 0.04
    # the growth acts this long after the last detected push (the swing in progress and the recovery steps) [s]
    capture_growth_hold: 1.5
    # then its share falls linearly to 0 over this [s]
    capture_growth_decay: 0.5
    # the CoM reference is kept within this of the estimate [m]
    com_reference_slack: 0.03
    # planned joint speeds stay within this fraction of the URDF limits (headroom for the low level's feedback) [dimensionless]
    joint_velocity_fraction: 1.0
    # exact L1 slacks on the rows a measured state can violate (see slack_stages) and the estimate's joint angles projected into their limits (False: the seed's hard QP, which failed 48 ticks per 10,000 on the nao profile, docs/mpc.md)
    soft_constraints: true
    # with soft_constraints: solve the seed's hard QP first and the slacked QP only when it fails (a slacked QP takes ~5 more interior-point iterations even where its slacks stay zero)
    elastic: true
    # stages 0 … this − 1 have soft rows (sole velocity, joint velocity limits) and nodes 1 … this soft joint position limits; stage 0's sole rows are not eliminated [stages]
    slack_stages: 2
    # L1 weight of a stance sole's velocity row slack (per m/s or rad/s) [1/(m/s)]
    slack_stance_velocity: 1.0e+06
    # L1 weight of a swing sole's height or orientation row slack (per m/s or rad/s) [1/(m/s)]
    slack_swing_velocity: 1.0e+03
    # L1 weight of a joint velocity limit's slack [1/(rad/s)]
    slack_joint_velocity: 1.0e+04
    # L1 weight of a joint position limit's slack [1/rad]
    slack_joint_position: 1.0e+06
    # a plan whose largest slack exceeds this is not sent: the tick fails (excessive_slack) and the previous plan is shifted [SI unit of the row]
    slack_limit: 0.5
    # an iterate HPIPM stops at (iteration cap, minimum step) is used when all its residuals are at most this (0: never) [SI units of each residual]
    qp_accept_tol: 1.0e-04
    # HPIPM's initial barrier parameter of the slacked QP, of the order of the slack weights (they bound the multipliers); 0: the preset's [cost units]
    qp_mu0: 1.0e+03
    # unit of the QP's friction-edge multipliers (λ = this × the QP variable); 10 N took fewer iterations (docs/mpc.md) [N]
    qp_force_scale: 1.0
    # interior-point iteration cap per QP [iterations]
    qp_max_iter: 50
    # HPIPM's absolute tolerance on the stationarity, equality, inequality and complementarity residuals [SI units of each residual]
    qp_tol: 1.0e-06
    # a QP bound at or beyond ± this is absent (stands for infinity) [SI unit of each bound]
    bound_inf: 10000.0
    # QP of each Gauss-Newton step: eliminated = stage equality rows eliminated, HPIPM C API; structured = full OCP QP via CasADi's HPIPM
    qp_solver: eliminated
    # HPIPM preset, fastest to most robust: speed_abs, speed, balance, robust
    qp_mode: balance
    # the heading reference is kept within this of the estimate [rad]
    yaw_reference_slack: 0.2
    # time constant of the CoM reference's move to the sole corners' centre when standing on both soles [s]
    com_relax_time: 0.3
    # a foothold lies at most this far ahead of or behind the stance sole (its heading frame) [m]
    max_step_length: 0.16
    # a foothold keeps at least this fraction of the stance width from the stance sole, sideways [dimensionless]
    min_width_fraction: 1.0
    # a foothold lies at most this much wider than the stance width from the stance sole [m]
    max_extra_width: 0.15
    # walking sideways, this fraction of the trailing sole's lateral v_y T_swing / 2 foothold term is moved to the leading sole (the trailing one cannot close in past the stance width) [dimensionless]
    side_step_lead: 1.0
    # a foothold's yaw stays within this of the stance sole's [rad]
    max_foot_yaw: 0.4
    # added to the niceness the node inherits, as nice -n does (lower runs first when the CPU is contended; negative needs root or CAP_SYS_NICE, else a warning and the inherited one)
    nice_adjustment: -10
    # SCHED_FIFO priority of the node's main thread (1-99; 0: the normal scheduler at nice_adjustment). Needs root, CAP_SYS_NICE or an rtprio limit, else a warning and the normal scheduler
    realtime_priority: 0
