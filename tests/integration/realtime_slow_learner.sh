#!/usr/bin/env bash
# Real-time mode with a learner slower than a trial: the plant keeps its 1 kHz clock,
# the controller never waits for learning, and learning still converges, trials behind.
source "$(dirname "$0")/lib.sh"
# 0.5 s trials (0.25 s each way, 20 mm) at 1 kHz; the supervisor sleeps 0.7 s per update,
# so it learns every second or third trial; K = 0.5 to see convergence in 16 trials.
args=(--domain "$ITERUM_DOMAIN"
      --set experiment.timing=realtime --set experiment.trials=16 --set learning.gain=0.5 --set experiment.sample_time_s=0.001
      --set trajectory.distance_m=0.02 --set trajectory.move_time_s=0.25
      --set supervisor.artificial_delay_s=0.7)
iterum run "$CONFIG" --out "$WORK/rt" "${args[@]}" | tee "$WORK/rt.log"
t="$WORK/rt/trials.csv"
# The servo loop kept its rate (each trial of 501 samples about 0.501 s), late actuations
# (held by the plant) stayed rare: typically 0.2-2 % of samples on this 2-core virtual machine.
held="$(realtime_rate_kept "$WORK/rt" 16)"
# The learner lagged: from trial 3 on, the applied update is at least one trial old.
max_lag="$(column "$t" 4 | sort -n | tail -1)"
[ "$max_lag" -ge 1 ] || fail "the learner never lagged (max lag $max_lag): the delay was not injected"
# Learning converged anyway: the last trials are far better than the first. The median of
# the last four, so that one trial hit by a burst of late actuations (a hiccup of the
# virtual machine, held as hardware would) does not hide the trend.
first="$(column "$t" 3 | head -1)"
last="$(column "$t" 3 | tail -4 | sort -g | sed -n 2,3p | awk '{ s += $1 } END { print s / 2 }')"
awk -v f="$first" -v l="$last" 'BEGIN { exit !(l < 0.5 * f) }' || fail "e_rms $first -> $last (median of the last 4): no convergence"
pass "realtime: max lag $max_lag trials, $held held actuations, e_rms $first -> $last (median of the last 4)"
