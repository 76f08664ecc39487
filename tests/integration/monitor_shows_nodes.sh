#!/usr/bin/env bash
# iterum monitor, from outside the run: every node with its role, run, trial, errors and
# the plant's loop statistics; on an empty domain it says so and exits 1.
source "$(dirname "$0")/lib.sh"
out="$(iterum monitor --once --duration 1.5 --domain "$ITERUM_DOMAIN")" && fail "an empty domain reported nodes: $out"
grep -q "no node seen" <<< "$out" || fail "empty domain not reported: $out"
args=(--set experiment.trials=20 --set trajectory.move_time_s=1 --domain "$ITERUM_DOMAIN")
iterum run "$CONFIG" --out "$WORK/run" "${args[@]}" > "$WORK/run.log" 2>&1 & run=$!
for _ in $(seq 600); do [ -f "$WORK/run/trials.csv" ] && [ "$(tail -n +2 "$WORK/run/trials.csv" | wc -l)" -ge 2 ] && break; sleep 0.05; done
iterum monitor --once --duration 1.5 --domain "$ITERUM_DOMAIN" > "$WORK/monitor.txt" || fail "monitor saw nothing: $(cat "$WORK/monitor.txt")"
wait $run || fail "run failed: $(tail -5 "$WORK/run.log")"
cat "$WORK/monitor.txt"
for role in plant controller supervisor; do
  grep -Eq "^$role +[^ ]+ +[0-9]+ +[0-9]+ +running +[0-9]+/20" "$WORK/monitor.txt" || fail "no running $role row"
done
grep -Eq "^supervisor .* [0-9.]+ / [0-9.]+ um" "$WORK/monitor.txt" || fail "no e_max / e_rms of the supervisor"
grep -Eq "^plant .* [0-9]+ / [0-9]+ / [0-9]+ " "$WORK/monitor.txt" || fail "no loop statistics of the plant"
# The plant's status follows its loop (it said trial 0 all run long when the heartbeat
# always sent before the loop filled the status in).
trial_of() { grep -E "^$1 " "$WORK/monitor.txt" | awk '{print $6}' | cut -d/ -f1; }
[ "$(trial_of plant)" -ge "$(( $(trial_of controller) - 1 ))" ] && [ "$(trial_of plant)" -ge 2 ] ||
  fail "the plant's status lags: trial $(trial_of plant), the controller's $(trial_of controller)"
grep -Eq "^run [0-9]+: trial [0-9]+/20, [0-9]+ % of it \(controller\)$" "$WORK/monitor.txt" || fail "no trial progress line of the run"
run_id="$(grep -Eo "^run [0-9]+" "$WORK/monitor.txt" | head -1 | cut -d' ' -f2)"
grep -rq "$run_id" "$WORK/run/logs" || fail "run id $run_id is not the one the logs print"
pass "monitor showed the three nodes of the run"
