# Shared helpers of scripts/setup, scripts/test and scripts/demo (sourced, not run).
# shellcheck shell=bash
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${GAIT_VENV:-$ROOT/.venv}"
WS="$ROOT/ros2_ws"

die() {
  echo "setup: error: $*" >&2
  exit 1
}

# Activate the venv and the colcon overlay. colcon's setup.bash reads unset variables
# (COLCON_TRACE), so it is sourced with `set +u`.
activate_suite() {
  [ -x "$VENV/bin/python" ] || die "no .venv; run ./scripts/setup first."
  set +u
  if [ "${ROS_DISTRO:-}" = "jazzy" ] && [ -f /opt/ros/jazzy/setup.bash ]; then
    # shellcheck disable=SC1091
    source /opt/ros/jazzy/setup.bash
  fi
  # shellcheck disable=SC1091
  source "$VENV/bin/activate"
  if [ -f "$WS/install/setup.bash" ]; then
    # shellcheck disable=SC1091
    source "$WS/install/setup.bash"
  fi
  set -u
  # ament_python installs console scripts to install/<pkg>/lib/<pkg> (where `ros2 run` looks);
  # put them on PATH so that gaitctl and gaitplan are plain commands.
  local pkg
  for pkg in gait_mechanics gait_planner gait_executor gait_experiments servo_bridge gait_bringup; do
    PATH="$WS/install/$pkg/lib/$pkg:$PATH"
  done
  export PATH
  # The ROS wheels keep their shared libraries inside the venv.
  export AMENT_PREFIX_PATH="${AMENT_PREFIX_PATH:-$VENV}"
  export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
  export GAIT_SUITE_ROOT="$ROOT"
}
