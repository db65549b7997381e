#!/usr/bin/env bash
# The main job: a SIL run of the default experiment (E4, the BFSC unstart prevention and recovery
# case: config/experiments/e04_bfsc_unstart_recovery.yaml) on the ROS 2 node graph (each node its
# own process over DDS, lockstep), recorded to MCAP and analysed (runs/<name>_report/report.md).
# Bootstraps first.
# Extra arguments go to `ghv launch` (e.g. --params config/experiments/<other>.yaml).
set -euo pipefail
# shellcheck source=tools/_graph_env.sh
source "$(dirname "${BASH_SOURCE[0]}")/_graph_env.sh"
exec ghv launch --params config/experiments/e04_bfsc_unstart_recovery.yaml --analyze \
  --record "runs/e04_bfsc_unstart_recovery_$(date +%Y%m%d_%H%M%S).mcap" "$@"
