# Gait scheduler: command filter limits, gait timing, MPC horizon (docs/estimation_and_gait.md).
# Mirrors the node's schema defaults (CommandFilterParams, GaitParams, GaitNodeParams); ranges
# are checked at start. control_period, horizon_nodes, horizon_dt: config/stack_timing.yaml.
gait_scheduler:
  ros__parameters:
    # largest forward speed vx (the fastest walk without a fall on five start phases on the shipped nao profile, docs/walking.md) [m/s]
    max_forward_speed: 0.35
    # largest backward speed -vx [m/s]
    max_backward_speed: 0.2
    # largest sideways speed |vy| [m/s]
    max_lateral_speed: 0.15
    # largest turning rate |wz| (on the spot; combined with a speed the joint limit below holds) [rad/s]
    max_yaw_rate: 1.0
    # exponent p of the joint limit of combined requests: (s^p + |wz / limit|^p) <= 1, s the forward-sideways size below (2: an ellipse; larger values approach the per-axis limits alone)
    combined_limit_exponent: 2.0
    # exponent q of the joint limit's forward-sideways size s = (|vx / limit|^q + |vy / limit|^q)^(1/q) (2: at 0.25 m/s forward with 0.1 m/s sideways, inside the ellipse, the walk made 0.76-0.79 of v_y; on q = 1.2's limit, 0.95-1.05, docs/walking.md 'The sideways share')
    side_limit_exponent: 1.2
    # acceleration limit of vx and vy when speeding up (0.2: 1 s ramp to 0.2 m/s) [m/s^2]
    max_linear_acceleration: 0.2
    # acceleration limit of vx and vy when slowing down [m/s^2]
    max_linear_deceleration: 0.5
    # acceleration limit of wz (speeding up and slowing down) [rad/s^2]
    max_yaw_acceleration: 0.5
    # a request older than this is replaced by zero (the publisher died or went quiet; 0 disables). 1 s outlasts a keyboard's auto-repeat delay (X.Org: 660 ms), so a key held in teleop_twist_keyboard, which publishes only on key presses, drives without a stutter [s]
    command_timeout: 1.0
    # single-support (swing) duration of a step [s]
    swing_duration: 0.35
    # double support between two swings [s]
    double_support_duration: 0.05
    # double support that shifts the weight before the first swing of a start [s]
    start_double_support_duration: 0.3
    # apex height of the swing sole above the floor [m]
    swing_height: 0.03
    # downward sole speed at nominal touchdown [m/s]
    touchdown_speed: 0.0
    # steps taken after a stop request to bring the feet together, after the swing in progress
    closing_steps: 1
    # keep stepping when the command is zero
    step_in_place: false
    # a requested velocity within this of zero counts as standing [m/s, rad/s]
    standing_deadband: 0.001
    # fraction of a swing after which a measured contact ends it early
    touchdown_min_progress: 0.6
    # longest a swing waits past its nominal end for a measured touchdown [s]
    max_swing_extension: 0.05
    # downward speed reference of a sole swinging past its nominal end [m/s]
    late_descent_speed: 0.05
    # longest a double support waits past its end for the sole that will carry the next swing to be measured loaded [s]
    max_double_support_extension: 0.04
    # take a recovery step when the estimated capture point leaves the support polygon by more than capture_margin (standing, or in double support)
    recovery_steps: true
    # how far the capture point may lie outside the support polygon (convex hull of both soles' corners) before a recovery step [m]
    capture_margin: 0.0
    # least double support after a touchdown before a recovery swing lifts off [s]
    recovery_double_support: 0.05
    # how far the capture point may lie outside the next stance sole's polygon when a walking double support ends; beyond it, and nearer the other sole, the other sole swings [m]
    lift_off_margin: 0.04
    # end swings early/late from /state_estimate/contacts
    use_measured_contact: true
    # measured contact older than this (clock in use) is not used [s]
    contact_timeout: 0.1
    # added to the niceness the node inherits, as nice -n does (lower runs first when the CPU is contended; negative needs root or CAP_SYS_NICE, else a warning and the inherited one)
    nice_adjustment: -10
