#!/usr/bin/env bash
# A dead node is named by the launcher; a hung node is noticed by its peers' timeouts.
source "$(dirname "$0")/lib.sh"
args=(--domain "$ITERUM_DOMAIN" --set dds.stall_timeout_s=2)
find_node() { for _ in $(seq 200); do p="$(pgrep -f -- "iterum node $1 .*--domain $ITERUM_DOMAIN( |\$)" || true)"; [ -n "$p" ] && { echo "$p"; return; }; sleep 0.05; done; }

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

# 2. The plant hangs (SIGSTOP): the controller notices within its stall timeout.
"$ITERUM_BIN" run "$CONFIG" --out "$WORK/hung" "${args[@]}" > "$WORK/hung.log" 2>&1 &
pid=$!
plant="$(find_node plant)"
sleep 2
kill -STOP "$plant"
set +e; wait "$pid"; rc=$?; set -e
[ $rc -eq 1 ] || fail "exit status $rc after the plant hung: $(cat "$WORK/hung.log")"
# Whichever peer notices first names the plant: the controller (no measurement) or the
# supervisor (no status from the plant).
grep -Eq "controller: no measurement from the plant|supervisor: the plant has sent no status for" "$WORK/hung.log" ||
  fail "hang not reported: $(cat "$WORK/hung.log")"
# The launcher blames the frozen node (the OS reports it stopped), not the peer that gave up
# and exited first, on the terminal and in summary.json.
grep -Eq "node plant failed \(frozen: stopped by signal 19\)" "$WORK/hung.log" || fail "the frozen plant is not named: $(cat "$WORK/hung.log")"
grep -Eq "^iterum: failed: plant frozen \(stopped by signal 19 for [0-9.]+ s\)$" "$WORK/hung.log" || fail "no frozen verdict"
grep -q '"status": "failed: plant frozen (stopped by signal 19' "$WORK/hung/summary.json" ||
  fail "summary.json: $(grep status "$WORK/hung/summary.json")"
[ -z "$(nodes_alive)" ] || fail "nodes left: $(nodes_alive)"
pass "hung plant noticed: $(grep -m1 -E 'no measurement|no status' "$WORK/hung.log")"
