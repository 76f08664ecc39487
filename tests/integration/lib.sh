# Shared by the integration tests: each test gets its own scratch directory and its own
# DDS domain id (ITERUM_DOMAIN, set per test by CMake) so parallel tests never mix.
set -euo pipefail
: "${ITERUM_BIN:?}" "${ITERUM_DOMAIN:?}" "${ITERUM_SOURCE_DIR:?}"
CONFIG="$ITERUM_SOURCE_DIR/configs/ch3_ilc_pmlm.yaml"
WORK="$(mktemp -d "/tmp/iterum-it-$(basename "$0" .sh)-XXXXXX")"
cleanup_hooks=()
on_exit() {
  local rc=$?
  for h in "${cleanup_hooks[@]}"; do eval "$h" || true; done
  # No node of this test's domain may outlive it.
  pkill -KILL -f -- "--domain $ITERUM_DOMAIN( |\$)" 2>/dev/null || true
  if [ $rc -eq 0 ]; then rm -rf "$WORK"; else echo "(kept $WORK)"; fi
  exit $rc
}
trap on_exit EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }
pass() { echo "PASS: $*"; }

iterum() { "$ITERUM_BIN" "$@"; }

# Nodes of this test still alive (matched by their --domain argument).
nodes_alive() { pgrep -f -- "iterum node .*--domain $ITERUM_DOMAIN( |\$)" || true; }

# column N of trials.csv (1-based), data rows only
column() { tail -n +2 "$1" | cut -d, -f"$2"; }
