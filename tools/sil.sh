#!/usr/bin/env bash
# The main job: a SIL run of the default experiment (E1, config/experiments/e01_tracking.yaml) on
# the ROS 2 node graph (each node its own process over DDS, lockstep), recorded to MCAP and
# analysed (runs/<name>_report/report.md). Bootstraps first.
# Extra arguments go to `ghv launch` (e.g. --params config/experiments/<other>.yaml).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/bootstrap.sh"
# shellcheck disable=SC1091
source "$root/.venv/setup.bash"
# Local runs stay on this host unless the caller opened discovery (README, "Several hosts").
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
cd "$root"
exec ghv launch --params config/experiments/e01_tracking.yaml --analyze \
  --record "runs/e01_tracking_$(date +%Y%m%d_%H%M%S).mcap" "$@"
