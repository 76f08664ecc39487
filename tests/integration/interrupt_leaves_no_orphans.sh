#!/usr/bin/env bash
# Ctrl-C stops every node cleanly; a killed launcher takes its nodes with it; finished
# trials' files are complete and nothing is half-written.
source "$(dirname "$0")/lib.sh"
# Own process group (as a shell job would be), so a group signal is what Ctrl-C sends.
run_bg() { setsid "$ITERUM_BIN" run "$CONFIG" --out "$1" --domain "$ITERUM_DOMAIN" > "$1.log" 2>&1 & pid=$!; }

# 1. SIGINT (what Ctrl-C sends) to the launcher's process group, mid-trial.
run_bg "$WORK/int"
wait_trials "$WORK/int" 1
sleep 0.7
kill -INT -- "-$pid"
set +e; wait "$pid"; rc=$?; set -e
[ $rc -eq 130 ] || fail "interrupted run exit status $rc, expected 130: $(cat "$WORK/int.log")"
sleep 0.3
[ -z "$(nodes_alive)" ] || fail "nodes left after Ctrl-C: $(nodes_alive)"
ls -a "$WORK/int" | grep -q '\.tmp' && fail "temporary file left behind"
n="$(tail -n +2 "$WORK/int/trials.csv" | wc -l)"
for f in "$WORK/int"/trial_*.csv; do
  [ "$(wc -l < "$f")" -eq 12002 ] || fail "$f is incomplete"
done
[ "$(ls "$WORK/int"/trial_*.csv | wc -l)" -eq "$n" ] || fail "per-sample files do not match trials.csv"
pass "SIGINT: exit 130, no orphans, $n complete trials"

# 2. SIGKILL of the launcher alone: its nodes notice and go too.
run_bg "$WORK/kill"
wait_trials "$WORK/kill" 1
kill -KILL "$pid"
for _ in $(seq 100); do [ -z "$(nodes_alive)" ] && break; sleep 0.1; done
[ -z "$(nodes_alive)" ] || fail "nodes outlived a killed launcher: $(nodes_alive)"
pass "SIGKILL of the launcher: no orphans"
