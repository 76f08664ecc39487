#!/usr/bin/env bash
# A dead node is named by the launcher; a hung node is noticed by its peers' timeouts.
source "$(dirname "$0")/lib.sh"
args=(--domain "$ITERUM_DOMAIN" --set dds.stall_timeout_s=2)
find_node() { for _ in $(seq 200); do p="$(own_pids $1)"; [ -n "$p" ] && { echo "$p"; return; }; sleep 0.05; done; }

# 1. The plant is killed mid-run.
"$ITERUM_BIN" run "$CONFIG" --out "$WORK/dead" "${args[@]}" > "$WORK/dead.log" 2>&1 &
pid=$!
plant="$(find_node plant)"
[ -n "$plant" ] || fail "plant node not found"
sleep 2
kill -KILL "$plant"
set +e; wait "$pid"; rc=$?; set -e
[ $rc -eq 1 ] || fail "exit status $rc after the plant died: $(cat "$WORK/dead.log")"
grep -q "node plant failed (killed by signal" "$WORK/dead.log" || fail "plant not named: $(cat "$WORK/dead.log")"
[ -z "$(nodes_alive)" ] || fail "nodes left: $(nodes_alive)"
# A crash is not a stop: the status says which node died and how, not "interrupted" (the
# supervisor was stopped by the launcher), on the terminal, in summary.json and every log.
grep -q "^iterum: failed: plant died (signal 9)$" "$WORK/dead.log" || fail "no verdict on the terminal: $(cat "$WORK/dead.log")"
grep -q '"status": "failed: plant died (signal 9)"' "$WORK/dead/summary.json" ||
  fail "summary.json: $(grep status "$WORK/dead/summary.json")"
for role in plant controller supervisor; do
  grep -q "the launcher's verdict: failed: plant died (signal 9)" "$WORK/dead/logs/$role.log" || fail "$role.log has no verdict"
done
pass "dead plant named: failed: plant died (signal 9)"

# 2. The plant hangs (SIGSTOP): frozen past the stall timeout, it is declared dead by the
# launcher that owns it (the OS says it is stopped), within a second or two of the timeout.
# (Nodes without a launcher notice by their own timeouts: servo_node_death.)
"$ITERUM_BIN" run "$CONFIG" --out "$WORK/hung" "${args[@]}" > "$WORK/hung.log" 2>&1 &
pid=$!
plant="$(find_node plant)"
sleep 2
kill -STOP "$plant"
t0=$(date +%s.%N)
set +e; wait "$pid"; rc=$?; set -e
took=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
[ $rc -eq 1 ] || fail "exit status $rc after the plant hung: $(cat "$WORK/hung.log")"
awk -v t="$took" 'BEGIN { exit !(t < 8) }' || fail "the frozen plant was named after $took s"
# The launcher blames the frozen node (the OS reports it stopped), not the peer that gave up
# and exited first, on the terminal and in summary.json.
grep -Eq "node plant failed \(frozen: stopped by signal 19\)" "$WORK/hung.log" || fail "the frozen plant is not named: $(cat "$WORK/hung.log")"
grep -Eq "^iterum: failed: plant frozen \(stopped by signal 19 for [0-9.]+ s\)$" "$WORK/hung.log" || fail "no frozen verdict"
grep -q '"status": "failed: plant frozen (stopped by signal 19' "$WORK/hung/summary.json" ||
  fail "summary.json: $(grep status "$WORK/hung/summary.json")"
[ -z "$(nodes_alive)" ] || fail "nodes left: $(nodes_alive)"
pass "hung plant named in $took s: $(grep -m1 'failed: plant frozen' "$WORK/hung.log")"
