# Shared by the integration tests: each test gets its own scratch directory and its own
# DDS domain id (ITERUM_DOMAIN, set per test by CMake) so parallel tests never mix.
set -euo pipefail
: "${ITERUM_BIN:?}" "${ITERUM_DOMAIN:?}" "${ITERUM_SOURCE_DIR:?}"
# A domain id is private to a test within one ctest, not on the machine: other worktrees'
# and users' suites run the same tests on the same ids at the same time (seen: "the
# distributed run reports foreign writers", "an empty domain reported nodes"). As root,
# the test therefore re-runs itself in a network namespace of its own (loopback only)
# with a /dev/shm of its own (Fast DDS names its shared-memory ports by domain and
# participant id): nothing of another test's DDS traffic can reach it. Same process (exec), so
# ctest's signals and the EXIT trap below still apply; without root it runs as before.
if [ -z "${ITERUM_TEST_PRIVATE:-}" ] && [ "$(id -u)" -eq 0 ] && command -v unshare > /dev/null &&
   command -v ip > /dev/null && unshare --net --mount true 2> /dev/null; then
  export ITERUM_TEST_PRIVATE=1
  exec unshare --net --mount -- bash -c \
    'ip link set lo up && mount -t tmpfs -o mode=1777 iterum-test-shm /dev/shm && exec bash "$@"' bash "$0" "$@"
fi
CONFIG="$ITERUM_SOURCE_DIR/configs/ch3_ilc_pmlm.yaml"
WORK="$(mktemp -d "/tmp/iterum-it-$(basename "$0" .sh)-XXXXXX")"
cleanup_hooks=()
# Processes of this test are found by their command line: this build's binary (as
# /proc/self/exe names it, so the launcher's children match too) and --domain N. Another
# worktree's or user's tests use the same domain ids on this machine at the same time:
# a pattern without the binary would fault or kill their nodes.
ITERUM_BIN_RE="$(realpath "$ITERUM_BIN" | sed 's/[][\\.^$*+?(){}|]/\\&/g')"
# own_pids [ROLE] [DOMAIN]: nodes (of ROLE; any process of this binary without ROLE) of
# DOMAIN (default ITERUM_DOMAIN) that this build started.
own_pids() {
  local what="^$ITERUM_BIN_RE .*"
  [ -n "${1:-}" ] && what="^$ITERUM_BIN_RE node $1 .*"
  pgrep -f -- "$what--domain ${2:-$ITERUM_DOMAIN}( |\$)" || true
}
kill_own() { pkill -KILL -f -- "^$ITERUM_BIN_RE .*--domain ${1:-$ITERUM_DOMAIN}( |\$)" 2> /dev/null || true; }
on_exit() {
  local rc=$?
  for h in "${cleanup_hooks[@]}"; do eval "$h" || true; done
  # No node of this test's domain may outlive it.
  kill_own
  if [ $rc -eq 0 ]; then rm -rf "$WORK"; else echo "(kept $WORK)"; fi
  exit $rc
}
trap on_exit EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }
pass() { echo "PASS: $*"; }

iterum() { "$ITERUM_BIN" "$@"; }

# The start of a log line of role $1 (core/log: "<date> <time> [role@host] level: "), as a
# pattern for grep and grep -E, e.g. grep -q "$(said plant)joined run" plant.log.
said() { printf '\\[%s@[^]]*] [a-z]*: ' "$1"; }
# Lines of file $1 that are not in the log's format (none: every line is a log line).
not_log_lines() { grep -Ev '^[0-9]{4}-[0-9]{2}-[0-9]{2} [0-9]{2}:[0-9]{2}:[0-9]{2}\.[0-9]{6} \[[a-z][a-z0-9_-]*@[^]]+] (trace|debug|info|warn|error): ' "$1" || true; }

# Nodes of this test still alive (matched by their --domain argument).
nodes_alive() { pgrep -f -- "^$ITERUM_BIN_RE node .*--domain $ITERUM_DOMAIN( |\$)" || true; }

# Until trials.csv in directory $1 has $2 rows, at most 120 s.
wait_trials() {
  for _ in $(seq 1200); do
    [ -f "$1/trials.csv" ] && [ "$(tail -n +2 "$1/trials.csv" | wc -l)" -ge "$2" ] && return 0
    sleep 0.1
  done
  fail "no $2 trials in $1"
}

# column N of trials.csv (1-based), data rows only
column() { tail -n +2 "$1" | cut -d, -f"$2"; }

# A real-time run of 0.5 s trials (501 samples at 1 kHz) in results directory $1 with $2
# trials kept its rate (each trial 0.45-0.60 s) and held fewer than 5 % of its actuations
# (so one hiccup of the virtual machine does not fail a test). $3: the plant nodes (default
# 1); trials.csv sums their held actuations (each node holds on its own clock), so the bound
# is 5 % of each node's. Prints the held count.
realtime_rate_kept() {
  local nodes="${3:-1}"
  [ "$(tail -n +2 "$1/trials.csv" | wc -l)" -eq "$2" ] || fail "expected $2 trials"
  awk -F, 'NR > 1 && ($2 < 0.45 || $2 > 0.60) { print "trial " $1 " took " $2 " s, expected ~0.501"; bad = 1 }
           END { exit bad }' "$1/timing.csv" >&2 || fail "loop rate"
  local held
  held="$(column "$1/trials.csv" 5 | awk '{ s += $1 } END { print s + 0 }')"
  [ "$held" -lt $(($2 * nodes * 501 / 20)) ] || fail "$held held actuations (of $2 trials x 501 steps x $nodes plant nodes)"
  echo "$held"
}

# A network namespace of this test's own ($ns) with loopback up and an "external" interface
# ext0 (an address that exists only there; multicast is routed through it): a localhost run
# inside it must send nothing through ext0 (tx counts ext0's packets). Needs root and
# iproute2; returns 1 if the namespace cannot be made.
make_probe_namespace() {
  [ "$(id -u)" -eq 0 ] && command -v ip > /dev/null || return 1
  ns="iterum-$1-$ITERUM_DOMAIN-$$"
  ip netns add "$ns" || return 1
  cleanup_hooks+=("ip netns delete $ns")
  ip netns exec "$ns" sysctl -qw net.ipv6.conf.all.disable_ipv6=1 net.ipv6.conf.default.disable_ipv6=1
  ip -n "$ns" link set lo up
  ip -n "$ns" link add ext0 type veth peer name ext1
  ip -n "$ns" addr add 198.18.7.1/24 dev ext0   # benchmark range, only inside this namespace
  ip -n "$ns" link set ext0 up
  ip -n "$ns" link set ext1 up
  ip -n "$ns" route add 224.0.0.0/4 dev ext0     # where multicast leaves without the whitelist
  sleep 0.5  # let link-up settle
}
tx() { ip netns exec "$ns" cat /sys/class/net/ext0/statistics/tx_packets; }
