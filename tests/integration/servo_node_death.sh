#!/usr/bin/env bash
# A plant or controller killed (SIGKILL) early, mid-trial or at a trial boundary: the
# others notice within dds.stall_timeout_s, the plant holds its safe state, every node
# names the dead one, and the trials finished before the death stay on disk, exactly as
# an uninterrupted run wrote them, with a summary saying the run failed and why.
source "$(dirname "$0")/lib.sh"
args=(--set experiment.trials=6 --set trajectory.move_time_s=0.5 --set trajectory.distance_m=0.05
      --set dds.stall_timeout_s=2 --domain "$ITERUM_DOMAIN")
iterum run "$CONFIG" --mode inprocess --out "$WORK/ref" "${args[@]}" > /dev/null
rows() { [ -f "$1/trials.csv" ] && tail -n +2 "$1/trials.csv" | wc -l || echo 0; }
wait_rows() { for _ in $(seq 1200); do [ "$(rows "$1")" -ge "$2" ] && return 0; sleep 0.02; done; fail "no $2 trials in $1"; }
pid_of() { own_pids $1; }

for victim in controller plant; do
  for point in early mid_trial boundary; do
    name="$victim-$point" out="$WORK/$victim-$point"
    run_id=$((RANDOM * 7 + 13))
    node() { iterum node "$1" --config "$CONFIG" --run-id "$run_id" "${args[@]}" "${@:2}"; }
    node supervisor --out "$out" > "$WORK/$name-supervisor.log" 2>&1 & sup=$!
    node controller > "$WORK/$name-controller.log" 2>&1 & ctl=$!
    node plant > "$WORK/$name-plant.log" 2>&1 & plant=$!
    case $point in
      # Early: just after it joined the run (a node killed before it ever joined cannot be
      # missed by the others: they wait for it up to dds.trial_timeout_s, as at any start).
      early) for _ in $(seq 600); do grep -q "joined run" "$WORK/$name-$victim.log" && break; sleep 0.02; done
             sleep 0.2 ;;
      mid_trial) wait_rows "$out" 1; sleep 0.4 ;;
      boundary) wait_rows "$out" 2 ;;
    esac
    done_before="$(rows "$out")"
    victim_pid="$(pid_of "$victim")"
    [ -n "$victim_pid" ] || fail "$name: the $victim was gone before the kill ($(rows "$out") trials done)"
    kill -KILL "$victim_pid"
    t0=$(date +%s.%N)
    for p in $sup $ctl $plant; do
      if wait $p; then
        [ "$p" = "$victim_pid" ] || fail "$name: a surviving node exited 0 after the $victim died"
      fi
    done
    took=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
    awk -v t="$took" 'BEGIN { exit !(t < 12) }' || fail "$name: the others took $took s to notice"
    case $victim in
      controller)
        grep -q "controller presumed dead, input set to zero (safe state)" "$WORK/$name-plant.log" ||
          fail "$name: plant did not go to its safe state: $(tail -2 "$WORK/$name-plant.log")" ;;
      plant)
        grep -q "no measurement from the plant" "$WORK/$name-controller.log" ||
          fail "$name: controller did not name the plant: $(tail -2 "$WORK/$name-controller.log")" ;;
    esac
    # The supervisor names the dead node (it may be waiting for a record or for discovery).
    # Either it saw the dead node fall silent, or the survivor's failure status names it.
    case $victim in
      plant) named="the plant has sent no status for|the controller stopped: no measurement from the plant" ;;
      controller) named="the controller has sent no status for|the plant stopped: no actuation from the controller" ;;
    esac
    if [ "$point" != early ]; then
      grep -Eq "$(said supervisor)($named)" "$WORK/$name-supervisor.log" ||
        fail "$name: supervisor did not name the $victim: $(tail -2 "$WORK/$name-supervisor.log")"
      grep -Eq '"status": "failed: ('"$named"')' "$out/summary.json" || fail "$name: summary does not say why"
    fi
    # What was written before the death is intact: the reference's first rows and files.
    n="$(rows "$out")"
    [ "$n" -ge "$done_before" ] || fail "$name: trials lost ($n < $done_before)"
    diff <(head -n $((n + 1)) "$WORK/ref/trials.csv") "$out/trials.csv" > /dev/null 2>&1 || [ "$n" -eq 0 ] ||
      fail "$name: trials.csv differs from the uninterrupted run's first $n rows"
    for k in $(seq 1 "$n"); do
      f=$(printf 'trial_%03d.csv' "$k"); cmp "$WORK/ref/$f" "$out/$f" || fail "$name: $f corrupted"
    done
    ls -a "$out" | grep -q '\.tmp' && fail "$name: temporary file left"
    pass "$name: others stopped in $took s, $n finished trials kept intact"
  done
done

# Real time: the controller killed mid-run. The plant holds its last input, goes to its safe
# state after dds.stall_timeout_s of missed deadlines, and every node exits, its DDS teardown
# included (a hung Fast DDS teardown is cut short by TeardownWatchdog), the controller named.
rt_args=(--set experiment.trials=20 --set experiment.timing=realtime --set experiment.sample_time_s=0.001
         --set trajectory.move_time_s=0.25 --set dds.stall_timeout_s=1 --domain "$ITERUM_DOMAIN")
name=realtime-controller out="$WORK/$name" run_id=$((RANDOM * 7 + 13))
rt_node() { iterum node "$1" --config "$CONFIG" --run-id "$run_id" "${rt_args[@]}" "${@:2}"; }
rt_node supervisor --out "$out" > "$WORK/$name-supervisor.log" 2>&1 & sup=$!
rt_node controller > "$WORK/$name-controller.log" 2>&1 & ctl=$!
rt_node plant > "$WORK/$name-plant.log" 2>&1 & plant=$!
wait_rows "$out" 2
victim_pid="$(pid_of controller)"
[ -n "$victim_pid" ] || fail "$name: the controller was gone before the kill"
kill -KILL "$victim_pid"
t0=$(date +%s.%N)
for p in $sup $plant; do
  if wait $p; then fail "$name: a surviving node exited 0 after the controller died"; fi
done
wait $ctl || true
took=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
awk -v t="$took" 'BEGIN { exit !(t < 12) }' || fail "$name: the others took $took s to stop"
grep -Eq "$(said plant)no actuation for 1(\.0*)? s: controller presumed dead, input set to zero \(safe state\)" \
  "$WORK/$name-plant.log" || fail "$name: plant did not go to its safe state: $(tail -2 "$WORK/$name-plant.log")"
grep -Eq "$(said supervisor)(the controller has sent no status for|the plant stopped: no actuation)" \
  "$WORK/$name-supervisor.log" || fail "$name: supervisor did not name the controller: $(tail -2 "$WORK/$name-supervisor.log")"
pass "$name: plant in its safe state, others stopped in $took s, $(rows "$out") trials kept"
