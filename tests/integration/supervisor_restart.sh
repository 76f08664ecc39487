#!/usr/bin/env bash
# A supervisor killed (SIGKILL) early, mid-trial or in the middle of a learning update,
# then restarted on the same results directory, resumes from its journal: the finished
# lockstep run is bit-identical to an uninterrupted one. `iterum run` restarts a dead
# supervisor by itself.
source "$(dirname "$0")/lib.sh"
# 1 s trials (2001 samples); learning takes 0.4 s, so a kill right after a record lands
# inside the update.
args=(--set experiment.trials=6 --set trajectory.move_time_s=0.5 --set trajectory.distance_m=0.05
      --set supervisor.artificial_delay_s=0.4 --domain "$ITERUM_DOMAIN")
iterum run "$CONFIG" --mode inprocess --out "$WORK/ref" "${args[@]}" > /dev/null

rows() { [ -f "$1/trials.csv" ] && tail -n +2 "$1/trials.csv" | wc -l || echo 0; }
wait_rows() {  # until DIR's trials.csv has N rows (at most 60 s)
  for _ in $(seq 1200); do [ "$(rows "$1")" -ge "$2" ] && return 0; sleep 0.05; done
  fail "no $2 trials in $1"
}
supervisor_pid() { own_pids supervisor; }
same_as_ref() {
  local f
  for f in trials.csv $(cd "$WORK/ref" && ls trial_*.csv); do
    cmp "$WORK/ref/$f" "$1/$f" || fail "$2: $f differs from the uninterrupted run"
  done
}

# Nodes by hand: kill the supervisor at a point, restart it, let the run finish.
for point in early mid_trial mid_update; do
  out="$WORK/$point"
  run_id=$((RANDOM * 7 + 11))
  node() { iterum node "$1" --config "$CONFIG" --run-id "$run_id" "${args[@]}" "${@:2}"; }
  node supervisor --out "$out" > "$WORK/$point-sup1.log" 2>&1 &
  node controller > "$WORK/$point-ctl.log" 2>&1 & ctl=$!
  node plant > "$WORK/$point-plant.log" 2>&1 & plant=$!
  case $point in
    early) sleep 0.5 ;;                          # before the first record
    mid_trial) wait_rows "$out" 2; sleep 0.5 ;;   # the 0.4 s update is over; trial 3 runs
    mid_update) wait_rows "$out" 3 ;;            # record 3 journaled, its update not yet sent
  esac
  pid="$(supervisor_pid)"; [ -n "$pid" ] || fail "$point: no supervisor to kill"
  kill -KILL "$pid"
  killed_at="$(rows "$out")"
  sleep 1.0                                      # the others wait at the barrier meanwhile
  kill -0 "$ctl" 2> /dev/null && kill -0 "$plant" 2> /dev/null || fail "$point: a node gave up while the supervisor was dead"
  node supervisor --out "$out" > "$WORK/$point-sup2.log" 2>&1 || fail "$point: restarted supervisor failed: $(tail -3 "$WORK/$point-sup2.log")"
  wait "$ctl" || fail "$point: controller failed: $(tail -3 "$WORK/$point-ctl.log")"
  wait "$plant" || fail "$point: plant failed: $(tail -3 "$WORK/$point-plant.log")"
  if [ "$point" != early ]; then
    grep -q "resuming run $run_id after trial" "$WORK/$point-sup2.log" || fail "$point: no resume reported: $(head -3 "$WORK/$point-sup2.log")"
  fi
  same_as_ref "$out" "$point"
  pass "$point: killed after $killed_at trials, resumed, bit-identical ($(tail -1 "$out/trials.csv"))"
done

# The launcher restarts a dead supervisor by itself.
iterum run "$CONFIG" --out "$WORK/auto" "${args[@]}" > "$WORK/auto.log" 2>&1 & launcher=$!
wait_rows "$WORK/auto" 2
pid="$(supervisor_pid)"; [ -n "$pid" ] || fail "launcher: no supervisor to kill"
kill -KILL "$pid"
wait "$launcher" || fail "launcher run failed: $(tail -5 "$WORK/auto.log")"
grep -q "supervisor died (killed by signal Killed); restarting it (1 of 3)" "$WORK/auto.log" || fail "restart not logged: $(cat "$WORK/auto.log")"
same_as_ref "$WORK/auto" "launcher restart"
pass "iterum run restarted the supervisor and the run is bit-identical"
