#!/usr/bin/env bash
# Create or refresh the workspace's Python environment (.venv) and build the workspace.
# Idempotent: a stamp file records the requirement files the venv was built from.
# With /opt/ros/jazzy present the venv sees that ROS (system site packages) and the
# ROS wheels of requirements-ros.txt are not installed.
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON=${PYTHON:-python3}
STAMP=.venv/.requirements.sha
if [ -f /opt/ros/jazzy/setup.bash ]; then
  ROS_MODE=system
  REQS="requirements.txt"
else
  ROS_MODE=wheels
  REQS="requirements.txt requirements-ros.txt"
fi
want=$(cat $REQS | sha256sum | cut -d' ' -f1)-$ROS_MODE

if [ ! -f "$STAMP" ] || [ "$(cat "$STAMP")" != "$want" ]; then
  echo "[setup] creating .venv ($ROS_MODE ROS)"
  if [ "$ROS_MODE" = system ]; then
    "$PYTHON" -m venv --system-site-packages .venv
  else
    "$PYTHON" -m venv .venv
  fi
  .venv/bin/python -m pip install --quiet --upgrade pip
  for r in $REQS; do .venv/bin/python -m pip install --quiet -r "$r"; done
  echo "$want" > "$STAMP"
fi

# shellcheck source=/dev/null
. scripts/ros_env.sh --no-install
# src/tf2_msgs provides tf2_msgs/msg/TFMessage where no ROS install does; a full Jazzy
# install's own tf2_msgs is used instead of it.
SKIP=()
if [ -d /opt/ros/jazzy/share/tf2_msgs ]; then SKIP=(--packages-skip tf2_msgs); fi
echo "[setup] colcon build"
colcon build --symlink-install "${SKIP[@]}" --event-handlers console_direct- \
  > log/colcon_build.txt 2>&1 \
  || { cat log/colcon_build.txt; exit 1; }

# The MPC's fast QP path (AVX2 HPIPM), once the workspace is built and importable.
scripts/install_fast_hpipm.sh
# The MPC's linearisation at -O2 (once per OCP; minutes of gcc the first time).
scripts/build_mpc_cache.sh
