#!/usr/bin/env bash
# A controller killed (SIGKILL) early, mid-trial or at a trial boundary, with
# dds.controller_resume_s set: the plant holds its safe state, `iterum run` starts a new
# controller, which replays its journal (the online RBF weights of (3.6) carry over from
# trial to trial) and resumes after the last trial the supervisor holds; the plant redoes
# that trial from the state it had when it began. The finished lockstep run is
# bit-identical to an uninterrupted one. Without the setting the run ends (servo_node_death).
source "$(dirname "$0")/lib.sh"
CONFIG="$ITERUM_SOURCE_DIR/configs/ch3_rbf_ilc_pmlm.yaml"
args=(--set experiment.trials=6 --set trajectory.move_time_s=0.5 --set trajectory.distance_m=0.05
      --set dds.stall_timeout_s=2 --set dds.controller_resume_s=30 --domain "$ITERUM_DOMAIN")
iterum run "$CONFIG" --mode inprocess --out "$WORK/ref" "${args[@]}" > /dev/null

rows() { [ -f "$1/trials.csv" ] && tail -n +2 "$1/trials.csv" | wc -l || echo 0; }
wait_rows() { for _ in $(seq 1200); do [ "$(rows "$1")" -ge "$2" ] && return 0; sleep 0.02; done; fail "no $2 trials in $1"; }
controller_pid() { own_pids controller; }

for point in early mid_trial boundary; do
  out="$WORK/$point"
  iterum run "$CONFIG" --out "$out" "${args[@]}" > "$WORK/$point.log" 2>&1 & launcher=$!
  case $point in
    early) for _ in $(seq 600); do grep -qs "joined run" "$out/logs/controller.log" && break; sleep 0.02; done
           sleep 0.3 ;;
    mid_trial) wait_rows "$out" 2; sleep 0.4 ;;
    boundary) wait_rows "$out" 3 ;;
  esac
  victim="$(controller_pid)"
  [ -n "$victim" ] || fail "$point: no controller to kill"
  kill -KILL "$victim"
  set +e; wait "$launcher"; rc=$?; set -e
  [ $rc -eq 0 ] || fail "$point: the run failed after the controller was replaced (exit $rc): $(tail -5 "$WORK/$point.log")"
  grep -q "controller died (killed by signal" "$WORK/$point.log" || fail "$point: the launcher did not report the death"
  grep -q "controller presumed dead, input set to zero (safe state); waiting up to" "$out/logs/plant.log" ||
    fail "$point: the plant did not hold its safe state: $(tail -3 "$out/logs/plant.log")"
  resumed="$(grep -o "a controller resumed the run at trial [0-9]*" "$out/logs/plant.log")" ||
    fail "$point: the plant did not resume"
  if [ "$point" != early ]; then
    grep -q "$(said controller)resuming run .* (replayed trials 1-" "$out/logs/controller.log" ||
      fail "$point: the new controller did not replay its journal: $(tail -3 "$out/logs/controller.log")"
  fi
  for f in trials.csv $(cd "$WORK/ref" && ls trial_*.csv); do
    cmp "$WORK/ref/$f" "$out/$f" || fail "$point: $f differs from the uninterrupted run"
  done
  [ -z "$(nodes_alive)" ] || fail "$point: nodes left: $(nodes_alive)"
  pass "$point: $resumed, the run is bit-identical to an uninterrupted one"
done
