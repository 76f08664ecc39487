#!/usr/bin/env bash
# Three hosts (network namespaces joined by a bridge, see netns_hosts.sh): plant,
# controller and supervisor each on its own host, UDP restricted to that host's address
# (dds.interfaces), found by each discovery method in turn: multicast, unicast initial
# peers, and a Fast DDS discovery server (`fastdds discovery`, fastdds-tools) on the
# supervisor's host. Each lockstep run is bit-identical to the same config run on
# localhost; its servo traffic crossed the links as UDP (no shared memory between hosts);
# unicast and server discovery send no multicast at all; without a server, server
# discovery finds nobody.
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/netns_hosts.sh"
netns_require_nft
# No multicast route on the hosts (they have no default route either): Fast DDS sends
# its multicast announcements out of the whitelisted interface (IP_MULTICAST_IF), so
# multicast discovery must work without one.
netns_create_hosts 3 --no-multicast-route
# 3 trials of 1001 samples (a 2 s cycle at 500 Hz): ~2 s over the links.
args=(--set experiment.trials=3 --set experiment.sample_time_s=0.002 --set trajectory.move_time_s=1)
steps=3003
iterum run "$CONFIG" --out "$WORK/ref" --domain "$ITERUM_DOMAIN" "${args[@]}" > "$WORK/ref.log" 2>&1 ||
  fail "localhost run failed: $(cat "$WORK/ref.log")"
count_udp() {  # fresh counters on every host: multicast UDP out, UDP to the server's port
  for h in 1 2 3; do
    netns_counters_clear $h
    netns_counter $h mcast 'ip daddr 224.0.0.0/4 meta l4proto udp'
    netns_counter $h server "ip daddr $(host_addr $MH_HOST_supervisor) udp dport $MH_SERVER_PORT"
  done
}
lo_tx() { host_exec "$1" cat /sys/class/net/lo/statistics/tx_packets; }
declare -A lo0
sum_count() { local s=0 h; for h in 1 2 3; do s=$((s + $(netns_count $h "$1"))); done; echo $s; }

# Every UDP socket of the node on host h is bound to h's own address (or, for multicast
# discovery, to the group 239.255.0.1): none to 0.0.0.0, 127.0.0.1 or anything else.
# Sampled with ss on every host while the run lasts.
sample_binds() {
  rm -f "$WORK/stop-sampling"
  while [ ! -e "$WORK/stop-sampling" ]; do
    for h in 1 2 3; do host_exec $h ss -Huanp | awk -v h=$h '/"iterum"/ { print h, $4 }'; done
    sleep 0.2
  done > "$WORK/binds.$MH_DISCOVERY"
}
check_binds() {
  local h socks bad
  for h in 1 2 3; do
    socks="$(awk -v h=$h '$1 == h { print $2 }' "$WORK/binds.$MH_DISCOVERY" | sort -u)"
    [ "$(echo "$socks" | grep -c .)" -ge 3 ] || fail "$MH_DISCOVERY: host $h: sockets seen: $socks"
    bad="$(echo "$socks" | grep -v -e "^$(host_addr $h):" -e '^239\.255\.0\.1:' || true)"
    [ -z "$bad" ] || fail "$MH_DISCOVERY: the node on host $h is bound outside its address: $bad"
    binds+="h$h: $(echo $socks); "
  done
}

for MH_DISCOVERY in multicast unicast server; do
  [ "$MH_DISCOVERY" = server ] && mh_start_discovery_server
  count_udp
  tx_plant0="$(netns_tx_packets 1)" tx_ctl0="$(netns_tx_packets 2)"
  for h in 1 2 3; do lo0[$h]="$(lo_tx $h)"; done
  binds=""
  sample_binds &
  sampler=$!
  mh_start "$MH_DISCOVERY" "$CONFIG" "${args[@]}"
  mh_wait || fail "$MH_DISCOVERY discovery failed: $(mh_logs "$MH_DISCOVERY")"
  touch "$WORK/stop-sampling"
  wait $sampler
  check_binds
  echo "$MH_DISCOVERY: UDP sockets: $binds"
  for f in trials.csv trial_001.csv trial_002.csv trial_003.csv; do
    cmp "$WORK/ref/$f" "$WORK/$MH_DISCOVERY/$f" || fail "$MH_DISCOVERY: $f differs from the localhost run"
  done
  # Every measurement left the plant's host and every actuation the controller's, as UDP.
  tx_plant=$(($(netns_tx_packets 1) - tx_plant0)) tx_ctl=$(($(netns_tx_packets 2) - tx_ctl0))
  [ "$tx_plant" -ge $steps ] && [ "$tx_ctl" -ge $steps ] ||
    fail "$MH_DISCOVERY: only $tx_plant / $tx_ctl packets sent by plant / controller for $steps steps"
  for role in plant controller supervisor; do
    ! grep -qi -e error -e "configured differently" "$WORK/$MH_DISCOVERY.$role.log" ||
      fail "$MH_DISCOVERY: $role reported: $(grep -i -e error -e "configured differently" "$WORK/$MH_DISCOVERY.$role.log")"
  done
  # Nothing on loopback either (but host 3's supervisor talks to the server on that host).
  for h in 1 2 3; do
    [ "$MH_DISCOVERY" = server ] && [ $h -eq "$MH_HOST_supervisor" ] && continue
    [ "$(lo_tx $h)" -eq "${lo0[$h]}" ] || fail "$MH_DISCOVERY: $(($(lo_tx $h) - lo0[$h])) packets on host $h's loopback"
  done
  mcast="$(sum_count mcast)" to_server="$(sum_count server)"
  case "$MH_DISCOVERY" in
    multicast) [ "$mcast" -gt 0 ] || fail "multicast discovery sent no multicast" ;;
    unicast) [ "$mcast" -eq 0 ] || fail "unicast discovery sent $mcast multicast packets" ;;
    server)
      [ "$mcast" -eq 0 ] || fail "server discovery sent $mcast multicast packets"
      [ "$to_server" -gt 0 ] || fail "no packet reached the discovery server's port"
      mh_stop_discovery_server ;;
  esac
  pass "$MH_DISCOVERY discovery: three hosts == localhost, bit for bit, in $MH_WALL s ($tx_plant packets from the plant's host, $tx_ctl from the controller's; $mcast multicast, $to_server to the server)"
done

# Control: server discovery with no server running matches nobody; every node gives up
# within its (shortened) trial timeout and says what it waited for.
MH_DISCOVERY=server
mh_start noserver "$CONFIG" "${args[@]}" --set dds.trial_timeout_s=3
! mh_wait || fail "server discovery without a server completed a run"
grep -q "no run start from the supervisor" "$WORK/noserver.plant.log" || fail "plant: $(cat "$WORK/noserver.plant.log")"
grep -q "no trial record 1 from the controller" "$WORK/noserver.supervisor.log" ||
  fail "supervisor: $(cat "$WORK/noserver.supervisor.log")"
pass "no discovery server: nothing matched ($(tail -n 1 "$WORK/noserver.plant.log"))"

# Control: a plant configured differently (another learning gain: another digest) never
# joins the run and says so.
MH_DISCOVERY=multicast
MH_EXTRA_plant="--set learning.gain=0.2"
mh_start differs "$CONFIG" "${args[@]}" --set dds.trial_timeout_s=3
! mh_wait || fail "a plant configured differently joined the run"
MH_EXTRA_plant=""
grep -q "ignoring run $MH_RUN_ID: configured differently" "$WORK/differs.plant.log" ||
  fail "no digest message: $(cat "$WORK/differs.plant.log")"
pass "a plant configured differently is refused: $(grep -m1 "configured differently" "$WORK/differs.plant.log")"
