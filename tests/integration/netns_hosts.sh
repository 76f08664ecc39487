# Three "hosts" on one machine, for the multi-host integration tests: network namespaces
# h1..hN, each with one veth link ("eth0") to a bridge that lives in a namespace of its
# own, so nothing is added to (or can leak into) the root namespace's network. Sourced
# after lib.sh (which it sources itself if needed):
#
#   source "$(dirname "$0")/lib.sh"
#   source "$(dirname "$0")/netns_hosts.sh"
#   netns_create_hosts 3                 # exit 77 (skip) when not root or no `ip netns`
#   host_exec 2 ip addr                  # run a command on host 2
#   netns_loss 2 10                      # drop 10 % of host 2's packets, in and out
#   netns_cut 2; sleep 3; netns_restore 2
#
# Addresses 10.77.<ITERUM_DOMAIN>.<host>/24 exist only inside the namespaces; namespace
# names carry ITERUM_DOMAIN and the build, so parallel tests (distinct domains, or
# another worktree's) never collide. The teardown (lib.sh's EXIT trap, which also runs on
# SIGTERM/SIGINT/SIGHUP) kills what runs inside the namespaces and deletes them with their
# links; after a SIGKILL of the test, the next run of a test with the same domain removes
# the leftovers before it starts.
if ! declare -p cleanup_hooks > /dev/null 2>&1; then source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"; fi
: "${ITERUM_DOMAIN:?}"

# it130-<build>-br, it130-<build>-h1, ...: <build> (a hash of this build's binary) keeps
# another worktree's run of the same test, at the same time, off these namespaces (its
# teardown deletes every namespace of its prefix).
NETNS_PREFIX="it${ITERUM_DOMAIN}-$(realpath "$ITERUM_BIN" | md5sum | cut -c1-6)"
NETNS_SUBNET="10.77.${ITERUM_DOMAIN}"
NETNS_COUNT=0
NETNS_NFT_TABLE="iterum_link"

netns_name() { if [ "$1" = br ]; then echo "$NETNS_PREFIX-br"; else echo "$NETNS_PREFIX-h$1"; fi; }
host_addr() { echo "$NETNS_SUBNET.$1"; }
host_exec() {
  local h=$1
  shift
  ip netns exec "$(netns_name "$h")" "$@"
}

# Exit 77 (ctest: skipped) unless we may create network namespaces.
netns_require() {
  if [ "$(id -u)" -ne 0 ]; then echo "SKIP: network namespaces need root"; exit 77; fi
  if ! command -v ip > /dev/null || ! ip netns list > /dev/null 2>&1; then
    echo "SKIP: 'ip netns' is not available (iproute2)"; exit 77
  fi
}
netns_require_nft() {
  command -v nft > /dev/null || { echo "SKIP: nft (nftables) is not installed"; exit 77; }
}

# Every namespace of this prefix: processes inside killed (by pid), namespace deleted
# (which destroys its veth ends and their peers, and the bridge).
netns_teardown() {
  local ns pid
  for ns in $(ip netns list 2> /dev/null | awk -v p="$NETNS_PREFIX-" 'index($1, p) == 1 { print $1 }'); do
    for pid in $(ip netns pids "$ns" 2> /dev/null); do kill -KILL "$pid" 2> /dev/null || true; done
    ip netns delete "$ns" 2> /dev/null || true
  done
}

# netns_create_hosts N [--no-multicast-route]
# Hosts 1..N at 10.77.<domain>.1..N, loopback up, IPv6 off (no DAD or router chatter),
# and a route for 224.0.0.0/4 on eth0: a host has no default route, and a plain socket
# sending to 239.255.0.1 without one fails with ENETUNREACH. Fast DDS does not need it
# (it names the whitelisted interface, IP_MULTICAST_IF): --no-multicast-route leaves it
# out, as multihost_discovery does to show that.
netns_create_hosts() {
  local n=$1 mroute=1 i br ns
  [ "${2:-}" = --no-multicast-route ] && mroute=0
  netns_require
  netns_teardown  # leftovers of a run of this test that was SIGKILLed
  br="$(netns_name br)"
  ip netns add "$br" 2> /dev/null || { echo "SKIP: cannot create a network namespace"; exit 77; }
  cleanup_hooks+=("netns_teardown")
  trap 'exit 143' TERM
  trap 'exit 130' INT
  trap 'exit 129' HUP
  ip netns exec "$br" sysctl -qw net.ipv6.conf.all.disable_ipv6=1 net.ipv6.conf.default.disable_ipv6=1
  ip -n "$br" link set lo up
  # No STP, no forward delay, no IGMP snooping: a dumb switch that floods multicast.
  ip -n "$br" link add br0 type bridge stp_state 0 forward_delay 0 mcast_snooping 0
  ip -n "$br" link set br0 up
  for i in $(seq 1 "$n"); do
    ns="$(netns_name "$i")"
    ip netns add "$ns"
    ip netns exec "$ns" sysctl -qw net.ipv6.conf.all.disable_ipv6=1 net.ipv6.conf.default.disable_ipv6=1
    ip -n "$ns" link set lo up
    ip -n "$br" link add "p$i" type veth peer name eth0 netns "$ns"
    ip -n "$br" link set "p$i" master br0
    ip -n "$br" link set "p$i" up
    ip -n "$ns" addr add "$(host_addr "$i")/24" dev eth0
    ip -n "$ns" link set eth0 up
    if [ $mroute -eq 1 ]; then ip -n "$ns" route add 224.0.0.0/4 dev eth0; fi
  done
  NETNS_COUNT=$n
  # Every host reaches every other one before a test starts.
  local j ok
  for i in $(seq 1 "$n"); do
    for j in $(seq 1 "$n"); do
      [ "$i" -eq "$j" ] && continue
      ok=0
      for _ in $(seq 50); do
        if netns_reaches "$i" "$(host_addr "$j")"; then ok=1; break; fi
        sleep 0.1
      done
      [ $ok -eq 1 ] || fail "host $i cannot reach host $j ($(host_addr "$j"))"
    done
  done
}

# netns_reaches HOST ADDRESS: true when a TCP connection from HOST to ADDRESS:9 is
# refused (the peer's kernel answered), false when it times out (no ping needed).
netns_reaches() {
  local out
  out="$(host_exec "$1" timeout 1 bash -c "exec 3<> /dev/tcp/$2/9" 2>&1 || true)"
  [[ "$out" == *"Connection refused"* ]]
}

# Packets sent / received on a host's link.
netns_tx_packets() { host_exec "$1" cat /sys/class/net/eth0/statistics/tx_packets; }
netns_rx_packets() { host_exec "$1" cat /sys/class/net/eth0/statistics/rx_packets; }

# netns_wait_rx HOST N [TIMEOUT_S]: waits until HOST's link has received N more packets
# (e.g. to act mid-trial, once the servo traffic of a trial is flowing).
netns_wait_rx() {
  local h=$1 n=$2 timeout=${3:-30} rx0 t=0
  rx0="$(netns_rx_packets "$h")"
  while [ $(($(netns_rx_packets "$h") - rx0)) -lt "$n" ]; do
    sleep 0.01
    t=$((t + 1))
    [ $t -lt $((timeout * 100)) ] || fail "host $h received fewer than $n packets in $timeout s"
  done
}

# netns_loss HOST PERCENT: drop PERCENT % of the packets leaving and (independently)
# PERCENT % of those arriving on HOST's link, at random (nftables inside HOST: the
# kernel has no netem here). Whole datagrams: the output hook sees a UDP datagram before
# IP fragmentation, the input hook after reassembly. Loopback is left alone.
netns_loss() {
  local h=$1 p=$2
  netns_require_nft
  netns_loss_clear "$h"
  host_exec "$h" nft -f - <<NFT
table inet $NETNS_NFT_TABLE {
  chain in {
    type filter hook input priority 0; policy accept;
    iifname "eth0" numgen random mod 100 < $p counter drop
  }
  chain out {
    type filter hook output priority 0; policy accept;
    oifname "eth0" numgen random mod 100 < $p counter drop
  }
}
NFT
}
netns_loss_clear() { host_exec "$1" nft delete table inet "$NETNS_NFT_TABLE" 2> /dev/null || true; }
# Packets dropped on HOST's link so far (in + out), from the nft counters.
netns_dropped() {
  host_exec "$1" nft list table inet "$NETNS_NFT_TABLE" 2> /dev/null |
    sed -n 's/.*counter packets \([0-9]*\).*/\1/p' | awk '{ s += $1 } END { print s + 0 }'
}

# netns_counter HOST NAME EXPR: counts the packets leaving HOST that match the nft
# expression EXPR (e.g. 'ip daddr 224.0.0.0/4 meta l4proto udp'); netns_count HOST NAME
# reads it. Counting only: nothing is dropped.
netns_counter() {
  local h=$1 name=$2 expr=$3
  netns_require_nft
  host_exec "$h" nft add table inet iterum_count
  host_exec "$h" nft add chain inet iterum_count out '{ type filter hook output priority -10; policy accept; }'
  host_exec "$h" nft add counter inet iterum_count "$name"
  host_exec "$h" nft add rule inet iterum_count out "$expr" counter name "$name"
}
netns_count() {
  host_exec "$1" nft list counter inet iterum_count "$2" | sed -n 's/.*packets \([0-9]*\).*/\1/p'
}
netns_counters_clear() { host_exec "$1" nft delete table inet iterum_count 2> /dev/null || true; }

# netns_cut HOST / netns_restore HOST: pull HOST's cable (its port on the bridge goes
# down: HOST's eth0 loses carrier, nothing passes either way), and plug it back in.
netns_cut() { ip -n "$(netns_name br)" link set "p$1" down; }
netns_restore() { ip -n "$(netns_name br)" link set "p$1" up; }

# ---------------------------------------------------------------------------------------
# Iterum on the hosts: plant on host 1, controller on host 2, supervisor on host 3, each
# `iterum node ROLE --config F --set dds.interfaces=[its address]` plus the discovery
# settings of MH_DISCOVERY (multicast, unicast or server; with server, `fastdds
# discovery` runs on host 3 and must have been started with mh_start_discovery_server).
MH_DISCOVERY=multicast
MH_SERVER_PORT=11811
MH_HOST_plant=1
MH_HOST_controller=2
MH_HOST_supervisor=3
declare -A MH_PID MH_RC

# The --set arguments of ROLE's host for MH_DISCOVERY.
mh_dds_args() {
  local h=$1 peers="" j
  echo "--set"
  echo "dds.interfaces=[$(host_addr "$h")]"
  case "$MH_DISCOVERY" in
    multicast) ;;
    unicast)
      for j in $(seq 1 "$NETNS_COUNT"); do
        [ "$j" -eq "$h" ] && continue
        peers+="${peers:+, }$(host_addr "$j")"
      done
      printf '%s\n' --set dds.discovery=unicast --set "dds.peers=[$peers]" ;;
    server)
      printf '%s\n' --set dds.discovery=server --set "dds.server.address=$(host_addr "$MH_HOST_supervisor")" \
        --set "dds.server.port=$MH_SERVER_PORT" --set dds.server.id=0 ;;
    *) fail "MH_DISCOVERY=$MH_DISCOVERY" ;;
  esac
}

# A Fast DDS discovery server (fastdds-tools) on the supervisor's host, id 0. `fastdds
# discovery` is a Python wrapper that runs fast-discovery-server as its child: both run
# in a session of their own (setsid), so mh_stop_discovery_server stops the pair.
mh_start_discovery_server() {
  command -v fastdds > /dev/null || { echo "SKIP: fastdds (Debian package fastdds-tools) is not installed"; exit 77; }
  local h=$MH_HOST_supervisor
  setsid ip netns exec "$(netns_name "$h")" fastdds discovery -i 0 -l "$(host_addr "$h")" -p "$MH_SERVER_PORT" \
    > "$WORK/discovery-server.log" 2>&1 &
  MH_SERVER_PID=$!
  for _ in $(seq 100); do
    host_exec "$h" ss -Hlun "sport = :$MH_SERVER_PORT" | grep -q . && return 0
    kill -0 "$MH_SERVER_PID" 2> /dev/null || fail "fastdds discovery exited: $(cat "$WORK/discovery-server.log")"
    sleep 0.05
  done
  fail "fastdds discovery does not listen on $(host_addr "$h"):$MH_SERVER_PORT: $(cat "$WORK/discovery-server.log")"
}
mh_stop_discovery_server() {
  [ -n "${MH_SERVER_PID:-}" ] || return 0
  kill -TERM -- "-$MH_SERVER_PID" 2> /dev/null || true
  wait "$MH_SERVER_PID" 2> /dev/null || true
  for _ in $(seq 100); do
    host_exec "$MH_HOST_supervisor" ss -Hlun "sport = :$MH_SERVER_PORT" | grep -q . || break
    sleep 0.05
  done
  ! host_exec "$MH_HOST_supervisor" ss -Hlun "sport = :$MH_SERVER_PORT" | grep -q . ||
    fail "the discovery server did not stop"
  MH_SERVER_PID=""
}

# mh_start NAME CONFIG [iterum args...]: the three nodes of one run, in the background;
# the supervisor writes $WORK/NAME, node logs go to $WORK/NAME.ROLE.log. MH_EXTRA_plant
# (and _controller, _supervisor) add arguments for one node.
mh_start() {
  local name=$1 cfg=$2 role h dds
  shift 2
  MH_RUN_ID=$(( (RANDOM << 30 | RANDOM << 15 | RANDOM) | 1 ))
  MH_T0=$(date +%s.%N)
  for role in supervisor controller plant; do
    eval "h=\$MH_HOST_$role"
    local extra=()
    [ "$role" = supervisor ] && extra=(--out "$WORK/$name")
    # MH_EXTRA_<role>: more arguments for that node alone (words without spaces)
    eval "extra+=(\${MH_EXTRA_$role:-})"
    mapfile -t dds < <(mh_dds_args "$h")
    host_exec "$h" "$ITERUM_BIN" node "$role" --config "$cfg" --run-id "$MH_RUN_ID" --domain "$ITERUM_DOMAIN" \
      "${dds[@]}" "$@" "${extra[@]}" > "$WORK/$name.$role.log" 2>&1 &
    MH_PID[$role]=$!
  done
}

# mh_wait: waits for the three nodes; MH_RC[role] = exit status, MH_WALL = seconds.
# Returns 0 when every node exited 0.
mh_wait() {
  local role bad=0
  for role in supervisor controller plant; do
    set +e
    wait "${MH_PID[$role]}"
    MH_RC[$role]=$?
    set -e
    [ "${MH_RC[$role]}" -eq 0 ] || bad=1
  done
  MH_WALL=$(awk -v a="$MH_T0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')
  return $bad
}

# mh_logs NAME: the three node logs, for a failure message.
mh_logs() {
  local role
  for role in plant controller supervisor; do
    echo "--- $role (exit ${MH_RC[$role]:-?}):"
    tail -n 15 "$WORK/$1.$role.log"
  done
}

# mh_run NAME CONFIG [args...]: one complete run that must succeed (wall time: MH_WALL).
mh_run() {
  local name=$1
  mh_start "$@"
  mh_wait || fail "$name ($MH_DISCOVERY discovery) failed: $(mh_logs "$name")"
}

# mh_wait_for_trial NAME TIMEOUT_S TRIAL: waits until run NAME's trials.csv (rewritten
# after every trial) has TRIAL rows.
mh_wait_for_trial() {
  local name=$1 timeout=$2 trial=$3 t=0
  while [ "$(tail -n +2 "$WORK/$name/trials.csv" 2> /dev/null | wc -l)" -lt "$trial" ]; do
    sleep 0.02
    t=$((t + 1))
    [ $t -lt $((timeout * 50)) ] || fail "$name: trial $trial not recorded within $timeout s: $(mh_logs "$name")"
  done
}
