# Parameters of the mujoco_sim node (schema: the fields of nao_locomotion.sim's SimParams and
# PacingParams and nao_sim_bridge/sim_parameters.py's SimNodeParams).
# control_period: config/stack_timing.yaml.
mujoco_sim:
  ros__parameters:
    profile: "nao"  # simulator profile: nao (NAO's motors, play, friction, 10 ms transport delay, 12-bit encoders, FSR and gyro errors, no yaw in the IMU angle; docs/simulator.md: it sets those parameters left at their defaults; bringup and the launch file then set the state estimator's yaw_source to gyro) or ideal (no drive, delay or sensor models)
    timestep: 0.001  # physics step [s]
    floor_friction: 1.0  # foot-floor Coulomb friction coefficient
    joint_damping: 0.01  # viscous damping of every joint [N·m·s/rad]
    armature_scale: 1.0  # factor on NAO's gearbox armature (reflected rotor inertia)
    contact_timeconst: 0.005  # contact stiffness time constant (>= 2 steps) [s]
    gear_friction: 0.0  # Coulomb friction of every drive as a fraction of its URDF effort limit (0.033: 0.1 N·m on the legs, SimSpark-SPL's joint friction)
    plant_seed: -1  # seed of the plant errors (link masses/CoM, friction, slope, uneven floor); -1: the URDF on a flat level floor
    mass_error: 0.1  # plant errors: largest relative mass error per link
    com_error: 0.1  # plant errors: largest relative centre-of-mass error per link and axis
    friction_range: [0.5, 1.0]  # plant errors: (low, high) foot-floor friction
    slope_max: 0.05235987755982989  # plant errors: largest floor slope (3 deg = 0.0524) [rad]
    unevenness: 0.004  # plant errors: largest height difference of the floor [m]
    bump_spacing: 0.1  # plant errors: distance between independent floor heights [m]
    floor_size: 12.0  # plant errors: half side of the uneven floor square [m]
    control_mode: "torque"  # low level: torque (PD + whole-body feed-forward), position (stiff servos, feed-forward as target offset) or stiffness (NAO's interface: position targets at the DCM rate, no feed-forward)
    torque_kp: 4.0  # torque-mode stiffness per N·m of motor limit [1/rad]
    torque_kd: 0.1  # torque-mode damping per N·m of motor limit [s/rad]
    servo_kp: 20.0  # position-servo (and hold) stiffness per N·m of motor limit [1/rad]
    servo_kd: 0.25  # position-servo damping per N·m of motor limit [s/rad]
    position_feedforward: true  # position mode: offset the target by tau_ff / Kp
    command_timeout: 0.2  # watchdog: sim time without a valid plan before the onboard fallback takes over [s]
    fallback: "step_down"  # onboard fallback when the watchdog trips: step_down (swing sole straight down, torso level over both soles), stand (servo to the standing pose), crouch (to a lower one) or hold (freeze the measured posture)
    fallback_settle_time: 0.4  # time the fallback takes from the measured posture to its safe one [s]
    fallback_centering: 0.0  # step_down fallback: how far the torso moves from where it is toward over the soles' midpoint (0: stays, 1: centred)
    fallback_crouch_knee: 0.2  # crouch fallback: knee bend added to the standing pose [rad]
    max_sole_force: 150.0  # commanded sole forces beyond this are scaled down [N]
    transport_delay: 0.0  # time from the low level's command to the motor boards applying it (a whole number of physics steps) [s]
    dcm_period: 0.01  # stiffness mode: period at which the position targets are refreshed (NAO's DCM cycle) [s]
    feedforward_period: 0.0  # the whole-body feed-forward is recomputed this often and held in between (0: every physics step; the nao profile: the DCM cycle) [s]
    stiffness_offset: "planned"  # stiffness mode: position targets = the plan (none), or the plan offset, over the servo stiffness, by the torques holding its posture still on the lever-rule weight split (static) or by the plan's whole-body feed-forward (planned)
    gyro_noise_std: 0.002  # gyro white noise std [rad/s]
    gyro_bias: [0.0, 0.0, 0.0]  # constant gyro bias (x, y, z) [rad/s]
    accel_noise_std: 0.02  # accelerometer white noise std [m/s^2]
    accel_bias: [0.0, 0.0, 0.0]  # constant accelerometer bias [m/s^2]
    orientation_noise_std: 0.001  # orientation noise (random rotation vector std) [rad]
    gyro_bias_std: 0.0  # std of the turn-on gyro bias per axis (drawn at reset) [rad/s]
    gyro_bias_walk: 0.0  # random walk of the gyro bias [rad/s/sqrt(s)]
    measures_yaw: true  # the IMU orientation includes yaw (false: roll and pitch only, as NAO's)
    noise_seed: 0  # seed of the sensor-noise generator
    motor_model: false  # model the drives: torque-speed line, heat and stiffness cut (false: the URDF effort limit at every speed)
    leg_no_load_speed: 8300.0  # leg motor no-load speed (8,300-8,700 published for V5/V6) [rpm]
    leg_stall_torque: 0.065  # leg motor stall torque (65-68 mNm published) [N·m]
    torque_constant: 0.0214  # leg motor torque per winding current (SimSpark-SPL's joint constants over the ratios) [N·m/A]
    winding_resistance: 6.44  # leg motor winding resistance (SimSpark-SPL) [Ohm]
    gear_efficiency: 0.8  # torque out / torque in of a gearbox (not published; an assumption)
    thermal_conductance: [0.0158, 0.0198]  # C_t of the 201.3 and 130.85 leg drives (SimSpark-SPL) [W/K]
    heat_capacity: [27.2, 43.6]  # C_h of the 201.3 and 130.85 leg drives (SimSpark-SPL) [J/K]
    ambient_temperature: 27.0  # ambient temperature T_env (SimSpark-SPL) [degC]
    initial_temperature: 27.0  # leg motor temperature at reset [degC]
    derate_start: 70.0  # temperature at which the stiffness starts to fall [degC]
    derate_end: 80.0  # temperature at and beyond which the stiffness is derate_min [degC]
    derate_min: 0.3  # stiffness factor at and beyond derate_end
    stiffness: 1.0  # commanded stiffness of every joint, NAO's torque limit
    thermal_period: 0.01  # period of the motor temperature update [s]
    play: 0.0  # gearbox play of each of play_joints (1.2 deg = 0.0209 rad; B-Human: 1.0-1.4 deg on a good robot) [rad]
    play_joints: ["LHipPitch", "LKneePitch", "LAnklePitch", "RHipPitch", "RKneePitch", "RAnklePitch"]  # the motor joints with play
    encoder_bits: 0  # joint encoder resolution per turn (NAO: 12); 0: exact positions and velocities [bit]
    velocity_window: 0.01  # encoders: window over which joint velocities are differentiated (a whole number of physics steps; NAO's DCM cycle is 10 ms) [s]
    fsr_noise_std: 0.0  # white noise per FSR pad reading [N]
    fsr_offset_std: 0.0  # std of each FSR pad's constant offset [N]
    fsr_nonlinearity: 0.0  # relative FSR reading error at fsr_full_scale (negative: under-reads as it saturates)
    fsr_full_scale: 25.0  # FSR pad range (NAO's read up to about 25 N each) [N]
    settle_time: 0.5  # standing time on hold when (re)setting [s]
    fallen_height: 0.2  # torso height below which the robot has fallen [m]
    fallen_tilt: 1.0  # torso tilt beyond which the robot has fallen [rad]
    push_duration: 0.1  # how long one /sim/external_wrench message acts [s]
    pacing: "realtime"  # realtime (wall-clock paced) or lockstep (wait for the plan of every control tick while an MPC publishes)
    real_time_factor: 1.0  # realtime pacing: sim seconds per wall second
    publish_rate: 100.0  # rate of /clock, /joint_states, /imu, foot wrenches and ground truth (sim time); 100 = NAO's DCM cycle (the low level runs every physics step regardless) [Hz]
    lockstep_start_wait: 60.0  # lockstep: wall time sim time stays at 0 waiting for a controller to appear (0: run at the real-time pace until one does) [s]
    lockstep_timeout: 1.0  # lockstep (and bounded real time): wall time to wait for a plan before advancing anyway [s]
    max_catch_up: 0.1  # realtime pacing: a lag (sim time) beyond which the world gives up catching up, re-anchors and counts an overrun [s]
    max_controller_lag: -1.0  # realtime pacing: sim time never runs more than this past the end of the control period of the newest tick answered (plan and sole wrenches), while a controller publishes: the world slows down instead of outrunning a slow controller (0: no latency in sim time, as lockstep but never faster than real time; 0.02: up to one period of latency; -1: unbounded, pure wall clock) [s]
    stats_period: 5.0  # wall period of the real-time-factor log [s]
    video_path: ""  # render the run to this MP4/GIF file (empty: off)
    video_fps: 25.0  # video frame rate (sim time) [Hz]
    video_width: 640  # video width [px]
    video_height: 480  # video height [px]
    # added to the niceness the node inherits, as nice -n does (lower runs first when the CPU is contended; negative needs root or CAP_SYS_NICE, else a warning and the inherited one)
    nice_adjustment: 0
