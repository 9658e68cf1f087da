# State estimator: contact hysteresis, base Kalman filter, sensor sync (docs/estimation_and_gait.md).
# Mirrors the node's schema defaults (EstimatorParams, EstimatorNodeParams); ranges are
# checked at start. control_period: config/stack_timing.yaml.
state_estimator:
  ros__parameters:
    # normal force above which a sole enters contact [N]
    contact_on_force: 12.0
    # normal force below which a sole leaves contact (below contact_on_force) [N]
    contact_off_force: 6.0
    # accelerometer noise density [m/s^2/sqrt(Hz)]
    accel_noise: 1.0
    # random walk of the base position [m/sqrt(s)]
    position_process_noise: 0.001
    # random walk of a stance sole (slip) [m/sqrt(s)]
    stance_foot_noise: 0.002
    # random walk of a swinging sole [m/sqrt(s)]
    swing_foot_noise: 10.0
    # noise of a sole's position relative to the torso from kinematics [m]
    kinematic_position_noise: 0.002
    # noise of the base velocity implied by a static stance sole [m/s]
    kinematic_velocity_noise: 0.03
    # noise of a stance sole's height on the floor [m]
    foot_height_noise: 0.003
    # gravity magnitude [m/s^2]
    gravity: 9.81
    # a gap between samples longer than this restarts the filter [s]
    max_sample_gap: 0.1
    # a stance sole whose kinematics jumps this far from its estimate in one sample restarts the filter (the robot was moved, e.g. a simulator reset) [m]
    max_kinematic_jump: 0.05
    # world x, y of the soles' midpoint when the filter starts [m]
    initial_feet_center: [0.0, 0.0]
    # imu: the IMU orientation's yaw; gyro: integrate yaw from the gyro (an IMU without yaw, as NAO's); auto: gyro when the IMU's orientation covariance gives its yaw as unknown (variance >= 1 rad^2, the simulator's nao profile), else imu
    yaw_source: "auto"
    # yaw_source gyro: assumed gyro bias uncertainty, for the reported yaw drift bound [rad/s]
    gyro_bias_std: 0.001
    # yaw_source gyro: gyro white noise density, for the reported yaw drift bound [rad/s/sqrt(Hz)]
    gyro_noise_density: 0.002
    # largest stamp difference between the messages of one sample [s]
    sync_tolerance: 0.0005
    # a sensor stream silent this long is reported stale [s (wall)]
    stale_timeout: 1.0
    # history per sensor subscription: shallow on the wall clock, so a node that falls behind drops old samples instead of fusing a growing backlog; deep in lockstep and bounded real time (bringup and the launch file set 500: the simulator may send a control period in one burst) [messages]
    sensor_queue_depth: 5
    # publish /state_estimate/odom at every sensor sample instead of at the first sample of each control period: the MPC reads one estimate per tick, and each message costs every subscriber a wake-up
    publish_every_sample: false
    # added to the niceness the node inherits, as nice -n does (lower runs first when the CPU is contended; negative needs root or CAP_SYS_NICE, else a warning and the inherited one)
    nice_adjustment: -10
