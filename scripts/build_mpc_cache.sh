#!/usr/bin/env bash
# The MPC's linearisation compiled at -O2 for the shipped configuration (gcc needs about
# 5 min once; the first-use -O1 build a fresh MPC makes in ~25 s evaluates ~1.7x slower,
# which the wall clock feels). A no-op when the cache already has it.
set -euo pipefail
cd "$(dirname "$0")/.."
set +u  # colcon's setup scripts read unset variables
# shellcheck source=/dev/null
. scripts/ros_env.sh
set -u
command -v gcc > /dev/null || exit 0
python -m nao_locomotion.mpc.build_cache --no-hpipm --if-missing \
  | sed 's/^/[setup] MPC -O2 build: /'
