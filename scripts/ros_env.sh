# Source me: a shell where the workspace's nodes run (what `ros2 run` uses).
#   . scripts/ros_env.sh            after `make` has built the workspace
# Equivalent by hand:
#   . .venv/bin/activate; export AMENT_PREFIX_PATH=$VIRTUAL_ENV; . install/setup.bash
_ws="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ -f /opt/ros/jazzy/setup.bash ]; then
  # shellcheck source=/dev/null
  . /opt/ros/jazzy/setup.bash
fi
# shellcheck source=/dev/null
. "$_ws/.venv/bin/activate"
export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
mkdir -p "$_ws/log"
if [ "${1:-}" != "--no-install" ] && [ -f "$_ws/install/setup.bash" ]; then
  # shellcheck source=/dev/null
  . "$_ws/install/setup.bash"
  # install/setup.bash resets the prefix path from its own record; keep the venv in it.
  case ":$AMENT_PREFIX_PATH:" in *":$VIRTUAL_ENV:"*) ;; *) export AMENT_PREFIX_PATH="$AMENT_PREFIX_PATH:$VIRTUAL_ENV";; esac
  # Without the ros2 CLI, put every node executable on PATH (what `ros2 run` would find).
  for _lib in "$_ws"/install/*/lib/*/; do
    case ":$PATH:" in *":${_lib%/}:"*) ;; *) PATH="${_lib%/}:$PATH";; esac
  done
  export PATH
  unset _lib
fi
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
export MUJOCO_GL=${MUJOCO_GL:-egl}
unset _ws
