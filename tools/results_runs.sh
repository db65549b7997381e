#!/usr/bin/env bash
# The graph runs behind the figures of docs/results.md: each experiment file flown on the node
# graph (lockstep), recorded to runs/results/*.mcap, analysed, and the comparisons drawn; the
# figures are copied to docs/results/. About 5 minutes on 2 cores.
set -euo pipefail
# shellcheck source=tools/_graph_env.sh
source "$(dirname "${BASH_SOURCE[0]}")/_graph_env.sh"
out=runs/results
mkdir -p "$out" docs/results
fly() {  # fly NAME FILE...
  local name=$1; shift
  local args=()
  for f in "$@"; do args+=(--params "config/experiments/$f.yaml"); done
  echo "[results] $name" >&2
  ghv launch "${args[@]}" --record "$out/$name.mcap" > "$out/$name.log" 2>&1
}
fly e01_tracking e01_tracking
for law in e02_tracking e02_smsc e03_bfsc; do fly "${law}_beta6" "${law}_beta6"; done
fly e04_bfsc_unstart_recovery e04_bfsc_unstart_recovery
fly e10_f16_sampled_data_T0p4 e10_f16_sampled_data_T0p4
fly e10_f16_continuous_zoh_T0p4 e10_f16_continuous_zoh_T0p4
ghv analyze "$out/e01_tracking.mcap" --out "$out/e01_report" > /dev/null
ghv analyze "$out/e04_bfsc_unstart_recovery.mcap" --out "$out/e04_report" > /dev/null
ghv compare "$out/e02_tracking_beta6.mcap" "$out/e02_smsc_beta6.mcap" "$out/e03_bfsc_beta6.mcap" \
  --labels tracking SMSC BFSC --out "$out/beta6_compare" > /dev/null
ghv compare "$out/e10_f16_sampled_data_T0p4.mcap" "$out/e10_f16_continuous_zoh_T0p4.mcap" \
  --labels sampled-data continuous+ZOH --out "$out/e10_compare" > /dev/null
for d in e01_report e04_report beta6_compare e10_compare; do
  for f in "$out/$d"/*.png; do cp "$f" "docs/results/${d}_$(basename "$f")"; done
done
ls docs/results
