#!/usr/bin/env bash
# The whole test suite, after the bootstrap (which does all set-up on a fresh machine).
# Extra arguments go to pytest, e.g. tools/test.sh -k dds
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/bootstrap.sh"
# shellcheck disable=SC1091
source "$root/.venv/setup.bash"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
cd "$root"
set +e
# The console script (not `python -m pytest`) keeps the repository root off sys.path, so the tests
# exercise the installed package, as a user would.
pytest "$@"
rc=$?
set -e
if [[ $rc -eq 5 ]]; then
  echo "tools/test.sh: pytest collected no tests; that is a failure, not a pass" >&2
  exit 1
fi
exit $rc
