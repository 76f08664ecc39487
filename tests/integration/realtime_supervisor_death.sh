#!/usr/bin/env bash
# Real time: the supervisor SIGKILLed mid-run. The servo loop never notices: it keeps the
# last update, keeps its rate and misses no more deadlines than usual; iterum run
# restarts the supervisor, which resumes from its journal, and learning goes on.
source "$(dirname "$0")/lib.sh"
args=(--domain "$ITERUM_DOMAIN"
      --set experiment.timing=realtime --set experiment.trials=16 --set learning.gain=0.5 --set experiment.sample_time_s=0.001
      --set trajectory.distance_m=0.02 --set trajectory.move_time_s=0.25)
iterum run "$CONFIG" --out "$WORK/rt" "${args[@]}" > "$WORK/rt.log" 2>&1 & run=$!
t="$WORK/rt/trials.csv"
for _ in $(seq 600); do [ -f "$t" ] && [ "$(tail -n +2 "$t" | wc -l)" -ge 4 ] && break; sleep 0.05; done
pid="$(own_pids supervisor)"
[ -n "$pid" ] || fail "no supervisor to kill"
kill -KILL "$pid"
wait $run || fail "the run failed: $(tail -8 "$WORK/rt.log")"
grep -q "supervisor died (killed by signal Killed); restarting it" "$WORK/rt.log" || fail "no restart: $(cat "$WORK/rt.log")"
[ "$(tail -n +2 "$t" | wc -l)" -eq 16 ] || fail "expected 16 trials, got $(tail -n +2 "$t" | wc -l)"
# The servo loop kept its rate through the death: every trial of 501 samples about 0.501 s.
awk -F, 'NR > 1 && ($2 < 0.45 || $2 > 0.60) { print "trial " $1 " took " $2 " s"; bad = 1 } END { exit bad }' \
  "$WORK/rt/timing.csv" || fail "the loop's rate changed"
held="$(column "$t" 5 | awk '{ s += $1 } END { print s + 0 }')"
[ "$held" -lt $((16 * 501 / 20)) ] || fail "$held held actuations"
# Learning resumed: the last trials are far better than the first.
first="$(column "$t" 3 | head -1)"
last="$(column "$t" 3 | tail -4 | sort -g | sed -n 2,3p | awk '{ s += $1 } END { print s / 2 }')"
awk -v f="$first" -v l="$last" 'BEGIN { exit !(l < 0.5 * f) }' || fail "e_rms $first -> $last: learning did not go on"
pass "realtime supervisor death: the loop kept 0.5 s trials, $held held actuations, e_rms $first -> $last"
