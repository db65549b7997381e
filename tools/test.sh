#!/usr/bin/env bash
# The whole test suite, after the bootstrap (which does all set-up on a fresh machine).
# Extra arguments go to pytest, e.g. tools/test.sh -k dds
#
# Two phases: the in-process tests (numerics, models, laws, recording, analysis) on both cores
# with pytest-xdist, then the tests that start ROS 2 node graphs (marker `graph`, set in
# test/conftest.py) one at a time: a lockstep graph already uses both cores, and the realtime
# tests measure rates and latencies that a second graph beside them would disturb.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/bootstrap.sh"
# shellcheck disable=SC1091
source "$root/.venv/setup.bash"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
cd "$root"
workers="${GHV_TEST_WORKERS:-2}"
# The console script (not `python -m pytest`) keeps the repository root off sys.path, so the tests
# exercise the installed package, as a user would.
phase() {  # phase NAME PYTEST-ARGS... -> exit status (5, nothing collected, is reported as 5)
  local name=$1; shift
  echo "=== tools/test.sh: $name ==="
  set +e
  pytest --durations=10 "$@"
  local rc=$?
  set -e
  return $rc
}
# Nodes that a test SIGKILLs (fault injection) cannot remove their Fast DDS shared-memory files
# from /dev/shm: remove those of dead processes before and after the phases (never fails).
dds_clean() { "$root/.venv/bin/python" -P -m ghv_ros.cli.dds_cleanup --label "[test.sh]" || true; }
dds_clean
t0=$SECONDS
phase "in-process tests ($workers workers)" -n "$workers" -m "not graph" "$@" && rc1=0 || rc1=$?
t1=$SECONDS
phase "node-graph tests (one at a time)" -m graph "$@" && rc2=0 || rc2=$?
dds_clean
echo "tools/test.sh: in-process phase $((t1 - t0)) s (exit $rc1), graph phase $((SECONDS - t1)) s (exit $rc2)"
if [[ $rc1 -eq 5 && $rc2 -eq 5 ]]; then
  echo "tools/test.sh: pytest collected no tests; that is a failure, not a pass" >&2
  exit 1
fi
for rc in "$rc1" "$rc2"; do
  if [[ $rc -ne 0 && $rc -ne 5 ]]; then
    exit "$rc"
  fi
done
exit 0
