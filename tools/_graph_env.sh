# Sourced by the tools that run the node graph: bootstrap, activate .venv, keep discovery on this
# host unless the caller opened it (README, "Isolation and several hosts"). Sets $root.
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/bootstrap.sh"
# shellcheck disable=SC1091
source "$root/.venv/setup.bash"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
cd "$root"
