#!/usr/bin/env bash
# Run the benchmarks (speed ratios measured in one run; never part of the test suite).
#   tools/bench.sh                 all of benchmarks/bench_*.py
#   tools/bench.sh bench_f16.py    one of them
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/bootstrap.sh"
"$root/.venv/bin/python" -m pip --disable-pip-version-check -q install \
    -r "$root/tools/requirements-bench.txt" -c "$root/tools/constraints.txt"
cd "$root"
if [[ $# -gt 0 ]]; then files=("${@/#/benchmarks/}"); else files=(benchmarks/bench_*.py); fi
for f in "${files[@]}"; do
  echo "=== $f"
  "$root/.venv/bin/python" "$f"
done
