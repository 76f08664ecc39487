#!/usr/bin/env bash
# Faults told right (issue 18): each role x {SIGKILL, SIGSTOP past the stall timeout, SIGSTOP
# within it} x {early, mid-trial, trial boundary}, under `iterum run` with
# dds.controller_resume_s set. Each case asserts the exit status, the node named on the
# terminal and in summary.json, and that every finished trial is byte-identical to an
# uninterrupted run's:
#   plant:      killed or frozen past the stall timeout: exit 1, "failed: plant died (signal 9)"
#               / "failed: plant frozen (stopped by signal 19 for N s)";
#   controller, supervisor: killed, or frozen past the stall timeout (the launcher kills it
#               for certain first), are replaced and the run completes, bit-identical;
#   any role frozen within the stall timeout: the others wait, the run completes.
# FAULT_MATRIX=full runs all 27 cases (ctest fault_matrix_full, label long, which
# scripts/test runs); the default runs 9, every role x fault once, the points rotated.
# Cases run in $LANES parallel lanes, each on a DDS domain of its own (ITERUM_DOMAIN + lane);
# the default run also checks nodes by hand (no launcher) on ITERUM_DOMAIN + LANES.
source "$(dirname "$0")/lib.sh"
MODE="${FAULT_MATRIX:-default}"
if [ "$MODE" = full ] && [ "${ITERUM_LONG_TESTS:-0}" != 1 ]; then
  echo "SKIP: the full fault matrix runs with ITERUM_LONG_TESTS=1 (scripts/test sets it)"
  exit 77
fi
LANES="${LANES:-3}"
# The stall timeout, 3 s: a freeze "within" it lasts STALL / 2 = 1 s, leaving 2 s for the
# frozen node to be scheduled again and answer. With 2 s (1 s of margin) the case failed
# at load 23 beside a parallel build: the plant, thawed after 1 s, sent its next
# measurement more than 1 s later and the controller's 2 s ran out (fault_matrix, 1 of 2).
STALL=3
args=(--set experiment.trials=5 --set trajectory.move_time_s=0.25 --set trajectory.distance_m=0.05
      --set dds.stall_timeout_s=$STALL --set dds.trial_timeout_s=30 --set dds.controller_resume_s=30)
for lane in $(seq 0 $((LANES - 1))); do
  cleanup_hooks+=("kill_own $((ITERUM_DOMAIN + lane))")
done
iterum run "$CONFIG" --mode inprocess --out "$WORK/ref" "${args[@]}" --domain "$ITERUM_DOMAIN" > /dev/null

rows() { [ -f "$1/trials.csv" ] && tail -n +2 "$1/trials.csv" | wc -l || echo 0; }

# One case: ROLE FAULT POINT DOMAIN. Prints PASS/FAIL lines; returns non-zero on failure.
run_case() {
  local role=$1 fault=$2 point=$3 domain=$4
  local name="$role-$fault-$point" out="$WORK/$role-$fault-$point"
  local log="$out.log" pid victim t0
  bad() { echo "FAIL: $name: $*" >&2; echo "  | $(tail -4 "$log" | tr '\n' '|')" >&2; return 1; }
  iterum run "$CONFIG" --out "$out" "${args[@]}" --domain "$domain" > "$log" 2>&1 & pid=$!
  node_pid() { own_pids "$role" "$domain" | head -1; }
  case $point in
    # Early: the controller has joined the run, no trial is done.
    early) for _ in $(seq 600); do grep -qs "joined run" "$out/logs/controller.log" && break; sleep 0.02; done
           sleep 0.2 ;;
    mid_trial) for _ in $(seq 1500); do [ "$(rows "$out")" -ge 1 ] && break; sleep 0.02; done; sleep 0.25 ;;
    boundary) for _ in $(seq 1500); do [ "$(rows "$out")" -ge 2 ] && break; sleep 0.01; done ;;
  esac
  victim="$(node_pid)"
  [ -n "$victim" ] || { bad "no $role to fault"; return 1; }
  local done_before; done_before="$(rows "$out")"
  case $fault in
    kill) kill -KILL "$victim" ;;
    stop_long) kill -STOP "$victim"; sleep $((STALL + 2)); kill -CONT "$victim" 2> /dev/null || true ;;
    stop_short)
      local t_stop=$EPOCHREALTIME
      kill -STOP "$victim"; sleep $((STALL / 2)); kill -CONT "$victim"
      # The harness itself late on a loaded host (seen once: a 1 s freeze the launcher saw
      # last 3.0 s): that was no short freeze; say so and let the lane run the case again.
      local frozen_s; frozen_s="$(awk -v a="$t_stop" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.2f", b - a }')"
      if awk -v f="$frozen_s" -v s="$STALL" 'BEGIN { exit !(f > s - 0.5) }'; then
        wait "$pid" || true
        echo "AGAIN: $name: the harness froze the $role for $frozen_s s, not $((STALL / 2)) s"
        rm -rf "$out.first" && mv "$out" "$out.first" && mv "$log" "$log.first"
        return 2
      fi ;;
  esac
  local rc; set +e; wait "$pid"; rc=$?; set -e
  local status; status="$(sed -n 's/^ *"status": "\(.*\)",\{0,1\}$/\1/p' "$out/summary.json" 2> /dev/null | head -1)"
  local expect_rc=0 expect_status=complete
  if [ "$role" = plant ] && [ "$fault" != stop_short ]; then
    expect_rc=1
    case $fault in
      kill) expect_status="failed: plant died (signal 9)" ;;
      stop_long) expect_status="failed: plant frozen (stopped by signal 19 for " ;;
    esac
  fi
  [ "$rc" -eq "$expect_rc" ] || { bad "exit status $rc, expected $expect_rc"; return 1; }
  [ "${status#"$expect_status"}" != "$status" ] || { bad "summary.json status '$status', expected '$expect_status'"; return 1; }
  if [ $expect_rc -ne 0 ]; then
    grep -q "^iterum: $expect_status" "$log" || { bad "the terminal does not say '$expect_status'"; return 1; }
    grep -q "node $role failed" "$log" || { bad "the terminal does not name the $role"; return 1; }
    local r
    for r in plant controller supervisor; do
      grep -q "the launcher's verdict: $expect_status" "$out/logs/$r.log" || { bad "$r.log has no verdict"; return 1; }
    done
  else
    case $role-$fault in
      controller-kill | supervisor-kill) grep -q "$(said launcher)$role died (killed by signal Killed); restarting it" "$log" ||
                                           { bad "no restart of the killed $role"; return 1; } ;;
      controller-stop_long | supervisor-stop_long)
        grep -Eq "$(said launcher)$role frozen \(stopped by signal 19 for [0-9.]+ s\): killed; restarting it" "$log" ||
          { bad "the frozen $role was not killed and replaced"; return 1; } ;;
      *-stop_short) ! grep -q "restarting it" "$log" || { bad "a node frozen within the stall timeout was replaced"; return 1; } ;;
    esac
  fi
  # Every finished trial as the uninterrupted run wrote it.
  local n; n="$(rows "$out")"
  if [ $expect_rc -eq 0 ]; then
    [ "$n" -eq 5 ] || { bad "$n trials, expected 5"; return 1; }
  fi
  [ "$n" -ge "$done_before" ] || { bad "trials lost ($n < $done_before)"; return 1; }
  if [ "$n" -gt 0 ]; then
    cmp -s <(head -n $((n + 1)) "$WORK/ref/trials.csv") "$out/trials.csv" || { bad "trials.csv differs from the uninterrupted run"; return 1; }
  fi
  local k
  for k in $(seq 1 "$n"); do
    f=$(printf 'trial_%03d.csv' "$k")
    cmp -s "$WORK/ref/$f" "$out/$f" || { bad "$f differs from the uninterrupted run"; return 1; }
  done
  [ -z "$(own_pids "" "$domain")" ] || { bad "nodes left"; return 1; }
  echo "PASS: $name: exit $rc, '$status', $n trials byte-identical"
}

cases=()
roles=(plant controller supervisor) faults=(kill stop_long stop_short) points=(early mid_trial boundary)
for i in 0 1 2; do
  for j in 0 1 2; do
    if [ "$MODE" = full ]; then
      for p in "${points[@]}"; do cases+=("${roles[$i]} ${faults[$j]} $p"); done
    else
      cases+=("${roles[$i]} ${faults[$j]} ${points[$(((i + j) % 3))]}")  # each point thrice, once per role and fault
    fi
  done
done

# Nodes by hand (no launcher to kill a frozen node): the supervisor frozen at a trial
# boundary for twice the stall timeout, then thawed. The controller waits at the barrier
# and its heartbeat says so; the plant, its actuation late, waits as long as the controller
# does instead of giving up after the stall timeout: the run completes, bit-identical.
# Then frozen for good with trial_timeout_s = 4 (and no controller resume): the controller
# gives up naming the supervisor's silence, from its heartbeats; the plant, why it stopped.
by_hand() {
  local domain=$1 out="$WORK/by-hand" run_id=$((RANDOM * 7 + 17)) sup ctl plant
  # node ROLE ...: exec'd in the background job, so $! is the node itself (SIGSTOP reaches it).
  node() { exec "$ITERUM_BIN" node "$1" --config "$CONFIG" --run-id "$run_id" "${args[@]}" --domain "$domain" "${@:2}"; }
  node supervisor --out "$out" > "$out-sup.log" 2>&1 & sup=$!
  node controller > "$out-ctl.log" 2>&1 & ctl=$!
  node plant > "$out-plant.log" 2>&1 & plant=$!
  for _ in $(seq 1500); do [ "$(rows "$out")" -ge 2 ] && break; sleep 0.01; done
  kill -STOP $sup; sleep $((2 * STALL)); kill -CONT $sup
  wait $sup && wait $ctl && wait $plant ||
    { echo "FAIL: by hand: a node failed while the supervisor was frozen: $(tail -2 "$out-plant.log" "$out-ctl.log")" >&2; return 1; }
  local f
  for f in trials.csv $(cd "$WORK/ref" && ls trial_*.csv); do
    cmp -s "$WORK/ref/$f" "$out/$f" || { echo "FAIL: by hand: $f differs" >&2; return 1; }
  done
  echo "PASS: by hand: supervisor frozen $((2 * STALL)) s at the barrier (stall timeout $STALL s), the run completes bit-identical"
  out="$WORK/by-hand-gone" run_id=$((run_id + 2))
  node() { exec "$ITERUM_BIN" node "$1" --config "$CONFIG" --run-id "$run_id" "${args[@]}" --set dds.trial_timeout_s=4 --set dds.controller_resume_s=0 --domain "$domain" "${@:2}"; }
  node supervisor --out "$out" > "$out-sup.log" 2>&1 & sup=$!
  node controller > "$out-ctl.log" 2>&1 & ctl=$!
  node plant > "$out-plant.log" 2>&1 & plant=$!
  for _ in $(seq 1500); do [ "$(rows "$out")" -ge 2 ] && break; sleep 0.01; done
  kill -STOP $sup
  ! wait $ctl || { echo "FAIL: by hand: the controller did not give up" >&2; return 1; }
  ! wait $plant || { echo "FAIL: by hand: the plant did not stop" >&2; return 1; }
  kill -KILL $sup; wait $sup 2> /dev/null || true
  grep -Eq "$(said controller)no learning update for trial [0-9]+ within 4.0* s \(the supervisor is silent for [0-9.]+ s\)" "$out-ctl.log" ||
    { echo "FAIL: by hand: the controller does not name the silent supervisor: $(tail -1 "$out-ctl.log")" >&2; return 1; }
  grep -q "no actuation from the controller .*(the controller stopped: no learning update" "$out-plant.log" ||
    { echo "FAIL: by hand: the plant does not say why the controller stopped: $(tail -1 "$out-plant.log")" >&2; return 1; }
  echo "PASS: by hand: $(grep -o 'no learning update.*' "$out-ctl.log" | head -1)"
}

# Lanes: case c runs in lane c % LANES, one after the other within a lane.
failed=0
for lane in $(seq 0 $((LANES - 1))); do
  (
    rc=0
    for c in $(seq "$lane" "$LANES" $((${#cases[@]} - 1))); do
      # shellcheck disable=SC2086
      r=0; run_case ${cases[$c]} $((ITERUM_DOMAIN + lane)) || r=$?
      # shellcheck disable=SC2086
      [ $r -eq 2 ] && { r=0; run_case ${cases[$c]} $((ITERUM_DOMAIN + lane)) || r=$?; }
      [ $r -eq 0 ] || rc=1
    done
    exit $rc
  ) &
  lane_pids+=($!)
done
if [ "$MODE" != full ]; then
  cleanup_hooks+=("kill_own $((ITERUM_DOMAIN + LANES))")
  by_hand $((ITERUM_DOMAIN + LANES)) & lane_pids+=($!)
fi
for p in "${lane_pids[@]}"; do wait "$p" || failed=1; done
[ $failed -eq 0 ] || fail "fault matrix ($MODE): a case failed (see above)"
pass "fault matrix ($MODE): ${#cases[@]} cases"
