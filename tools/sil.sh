#!/usr/bin/env bash
# The main job: a SIL run of the default experiment on the ROS 2 node graph (each node its own
# process over DDS), recorded to MCAP and summarised. Bootstraps first.
# Extra arguments go to `ghv launch` (e.g. --duration 30 --record runs/mine.mcap).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/bootstrap.sh"
# shellcheck disable=SC1091
source "$root/.venv/setup.bash"
# Local runs stay on this host unless the caller opened discovery (README, "Several hosts").
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
cd "$root"
exec ghv launch --analyze --record "runs/default_$(date +%Y%m%d_%H%M%S).mcap" "$@"
