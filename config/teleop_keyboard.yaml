# Keyboard teleop (docs/estimation_and_gait.md). teleop_twist_keyboard users: the scheduler clamps.
# Mirrors the node's schema defaults; ranges are checked at start.
teleop_keyboard:
  ros__parameters:
    # linear speed of a full key press [m/s]
    speed: 0.1
    # turning rate of a full key press [rad/s]
    turn: 0.3
    # rate the current command is re-published, so the gait scheduler's command timeout (1 s) never stops a command it is still giving (0: only on key presses, as teleop_twist_keyboard) [Hz]
    repeat_rate: 10.0
    # how often the keyboard is read [s]
    poll_period: 0.02
