#!/usr/bin/env bash
# Three hosts; the controller's cable is pulled mid-run (its port on the bridge goes down).
# 1. Lockstep, a 3 s cut mid-trial: the loop pauses (no trial completes during the cut),
#    resumes when the link is back (the stall timeout, 10 s, and Fast DDS' participant
#    lease, 10 s, both exceed the cut) and the run is bit-identical to the localhost run.
# 2. Real time, a 3 s cut with dds.stall_timeout_s = 1: the plant finds the controller
#    dead, sets its input to zero (safe state) and fails; the controller and supervisor
#    fail too, each naming what it missed.
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/netns_hosts.sh"
netns_create_hosts 3
ctl=$MH_HOST_controller

# 1. Lockstep.
# 3 trials of 6001 samples (the 6 s cycle at 1 kHz): 1-2 s per trial over the links.
args=(--set experiment.trials=3 --set experiment.sample_time_s=0.001 --set dds.stall_timeout_s=10)
iterum run "$CONFIG" --out "$WORK/ref" --domain "$ITERUM_DOMAIN" "${args[@]}" > "$WORK/ref.log" 2>&1 ||
  fail "localhost run failed: $(cat "$WORK/ref.log")"
rows() { tail -n +2 "$WORK/$1/trials.csv" 2> /dev/null | wc -l; }
mh_start cut "$CONFIG" "${args[@]}"
mh_wait_for_trial cut 60 1
netns_wait_rx "$MH_HOST_plant" 1000   # trial 2 under way: ~1000 actuations of its 6001 received
netns_cut "$ctl"
before=$(rows cut)
sleep 3
after=$(rows cut)
netns_restore "$ctl"
mh_wait || fail "lockstep run did not survive a 3 s cut: $(mh_logs cut)"
[ "$before" -eq 1 ] && [ "$after" -eq 1 ] || fail "trials recorded: $before at the cut, $after 3 s later: the loop did not pause"
for f in trials.csv trial_001.csv trial_002.csv trial_003.csv; do
  cmp "$WORK/ref/$f" "$WORK/cut/$f" || fail "$f differs after the cut"
done
# The controller's trial 2 took the cut: more than 3 s of wall time.
t2="$(awk -F, '$1 == 2 { print $2 }' "$WORK/cut/timing.csv")"
awk -v t="$t2" 'BEGIN { exit !(t > 3.0) }' || fail "trial 2 took $t2 s: was the cut mid-trial?"
pass "lockstep: 3 s cut of the controller's link in trial 2 (which took $t2 s): paused, resumed, bit-identical; run $MH_WALL s"

# 2. Real time: 0.5 s trials at 1 kHz (as realtime_slow_learner), stall timeout 1 s; the
# supervisor gives up 4 s after the last trial record.
rt=(--set experiment.timing=realtime --set experiment.trials=12 --set experiment.sample_time_s=0.001
    --set trajectory.distance_m=0.02 --set trajectory.move_time_s=0.25
    --set dds.stall_timeout_s=1 --set dds.trial_timeout_s=4)
mh_start rtcut "$CONFIG" "${rt[@]}"
mh_wait_for_trial rtcut 60 2
netns_cut "$ctl"
sleep 3
netns_restore "$ctl"
! mh_wait || fail "the real-time run completed although the controller was cut off for 3 s"
for role in plant controller supervisor; do
  [ "${MH_RC[$role]}" -eq 1 ] || fail "$role exit status ${MH_RC[$role]} (expected 1): $(mh_logs rtcut)"
done
grep -q "$(said plant)no actuation for 1.0* s: controller presumed dead, input set to zero (safe state)" \
  "$WORK/rtcut.plant.log" || fail "plant did not report the outage: $(cat "$WORK/rtcut.plant.log")"
grep -q "$(said controller)no measurement from the plant (trial [0-9]*, step [0-9]*) within 1.0* s" \
  "$WORK/rtcut.controller.log" || fail "controller did not report the outage: $(cat "$WORK/rtcut.controller.log")"
grep -Eq "$(said supervisor)(no trial record [0-9]* from the controller within 4.0* s|the controller has sent no status for|the plant stopped: no actuation (from the controller|for 1.0* s: controller presumed dead))" \
  "$WORK/rtcut.supervisor.log" || fail "supervisor did not report the outage: $(cat "$WORK/rtcut.supervisor.log")"
for role in plant controller supervisor; do echo "$role: $(grep -m1 "$(said "$role")no " "$WORK/rtcut.$role.log")"; done
done_trials=$(rows rtcut)
[ "$done_trials" -ge 2 ] && [ "$done_trials" -lt 12 ] || fail "$done_trials of 12 trials recorded"
pass "real time: 3 s cut > 1 s stall timeout after $done_trials trials: $(grep -o 'no actuation.*' "$WORK/rtcut.plant.log"); exit status 1 on all three hosts"
