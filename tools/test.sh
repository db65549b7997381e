#!/usr/bin/env bash
# The whole test suite, after the bootstrap (which does all set-up on a fresh machine).
# Extra arguments go to pytest, e.g. tools/test.sh -k dds
#
# Three phases: the in-process tests (numerics, models, laws, recording, analysis) on both cores
# with pytest-xdist; the tests that start ROS 2 node graphs (marker `graph`, set in
# test/conftest.py) and are marked `lockstep` (lockstep runs checked for equality and counts,
# whatever the machine's load), two at a time: a lockstep graph leaves a core idle while its
# nodes wait on each other; then the other graph tests one at a time: realtime tests measure
# rates and latencies that a second graph beside them would disturb, others signal or kill
# nodes at set moments (docs/design/test_phases.md has the measurements).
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
# --dist loadscope: a module's tests stay on one worker, so its module-scoped fixtures (flown
# experiments, some of them 20-40 s) are computed once, not once per worker (431 s against 537 s
# for this phase, measured).
phase "in-process tests ($workers workers)" -n "$workers" --dist loadscope -m "not graph" "$@" && rc1=0 || rc1=$?
t1=$SECONDS
phase "lockstep node-graph tests (two at a time)" -n 2 -m "graph and lockstep" "$@" && rc2=0 || rc2=$?
t2=$SECONDS
dds_clean
phase "other node-graph tests (one at a time)" -m "graph and not lockstep" "$@" && rc3=0 || rc3=$?
dds_clean
echo "tools/test.sh: in-process phase $((t1 - t0)) s (exit $rc1), lockstep graph phase $((t2 - t1)) s" \
     "(exit $rc2), other graph phase $((SECONDS - t2)) s (exit $rc3)"
if [[ $rc1 -eq 5 && $rc2 -eq 5 && $rc3 -eq 5 ]]; then
  echo "tools/test.sh: pytest collected no tests; that is a failure, not a pass" >&2
  exit 1
fi
for rc in "$rc1" "$rc2" "$rc3"; do
  if [[ $rc -ne 0 && $rc -ne 5 ]]; then
    exit "$rc"
  fi
done
exit 0
