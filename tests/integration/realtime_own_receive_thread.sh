#!/usr/bin/env bash
# Real time with realtime.servo_receive_port: the servo readers get receive threads (and
# UDP ports) of their own, one priority above the nodes' other DDS threads, and the run
# works as without: every trial at its rate, few held actuations, learning converging.
source "$(dirname "$0")/lib.sh"
port=$((7200 + 2 * (ITERUM_DOMAIN - 100)))  # below every DDS domain's ports; P and P + 1
last_cpu=$(($(nproc) - 1))
args=(--domain "$ITERUM_DOMAIN" --set experiment.timing=realtime --set experiment.trials=6 --set learning.gain=0.5
      --set experiment.sample_time_s=0.001 --set trajectory.distance_m=0.02 --set trajectory.move_time_s=0.25
      --set "realtime.servo_receive_port=$port" --set "realtime.servo_cpu=$last_cpu")
iterum run "$CONFIG" --out "$WORK/rt" "${args[@]}" > "$WORK/rt.log" 2>&1 &
run=$!
# While it runs, the plant listens on P and the controller on P + 1 (ss: the owning process).
seen=""
for _ in $(seq 1 100); do
  sockets="$(ss -uanp 2>/dev/null || true)"
  if grep -q "127.0.0.1:$port " <<<"$sockets" && grep -q "127.0.0.1:$((port + 1)) " <<<"$sockets"; then seen=1; break; fi
  sleep 0.1
done
wait $run || fail "the run failed: $(tail -8 "$WORK/rt.log")"
[ -n "$seen" ] || fail "no servo receive sockets on 127.0.0.1:$port and :$((port + 1)) while the run ran"
grep -q "$(said plant)servo samples on a receive thread of their own (UDP 127.0.0.1:$port" "$WORK/rt/logs/plant.log" ||
  fail "the plant did not report its own servo receive thread: $(head -5 "$WORK/rt/logs/plant.log")"
grep -q "$(said controller)servo samples on a receive thread of their own (UDP 127.0.0.1:$((port + 1))" "$WORK/rt/logs/controller.log" ||
  fail "the controller did not report its own servo receive thread"
t="$WORK/rt/trials.csv"
held="$(realtime_rate_kept "$WORK/rt" 6)"
first="$(column "$t" 3 | head -1)"
last="$(column "$t" 3 | tail -1)"
awk -v f="$first" -v l="$last" 'BEGIN { exit !(l < 0.8 * f) }' || fail "e_rms $first -> $last: no convergence"
pass "realtime, own servo receive threads on UDP $port/$((port + 1)): $held held actuations, e_rms $first -> $last"
