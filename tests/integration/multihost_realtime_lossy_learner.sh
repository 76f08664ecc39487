#!/usr/bin/env bash
# Real time over three hosts, the learner far away: the supervisor's host drops 10 % of
# its packets each way, and the supervisor sleeps 0.7 s per update (a learner slower than
# a 0.5 s trial). The plant keeps its 1 kHz clock with the controller (their links are
# clean), the controller never waits for learning, trial records and updates are
# repaired across the lossy link, and learning still converges, trials behind.
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/netns_hosts.sh"
netns_require_nft
netns_create_hosts 3
# As realtime_slow_learner: 0.5 s trials (0.25 s each way, 20 mm) at 1 kHz, K = 0.5.
args=(--set experiment.timing=realtime --set experiment.trials=16 --set learning.gain=0.5
      --set experiment.sample_time_s=0.001 --set trajectory.distance_m=0.02 --set trajectory.move_time_s=0.25
      --set supervisor.artificial_delay_s=0.7)
netns_loss "$MH_HOST_supervisor" 10
mh_run rt "$CONFIG" "${args[@]}"
drops="$(netns_dropped "$MH_HOST_supervisor")"
t="$WORK/rt/trials.csv"
cat "$WORK/rt.supervisor.log"
[ "$(tail -n +2 "$t" | wc -l)" -eq 16 ] || fail "expected 16 trials"
[ "$drops" -gt 0 ] || fail "no packet dropped on the supervisor's link: the loss was not applied"
# trials.csv columns by name (e_rms may carry its unit: e_rms_um).
named() {
  awk -F, -v n="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == n || index($i, n "_") == 1) c = i
                               if (!c) exit 1; next }
                     { print $c }' "$1" || fail "no column $2 in $1: $(head -n1 "$1")"
}
# Trial records (501 samples x 7 channels, ~28 KB) and updates crossed the lossy link.
lagged="$(named "$t" lag_trials | awk '$1 > 0 { n++ } END { print n + 0 }')"
max_lag="$(named "$t" lag_trials | sort -n | tail -1)"
[ "$lagged" -gt 0 ] || fail "lag_trials is 0 in every trial: the learner never lagged"
# The servo loop kept its rate: a trial of 501 samples takes 0.501 s on the plant's clock.
# timing.csv is the controller's view (first to last sample), which a scheduling hiccup at
# a trial's start shortens or stretches: the median must be on the clock, every trial
# after the first within 40 % (the first also holds the wait for the plant's start).
median="$(tail -n +2 "$WORK/rt/timing.csv" | cut -d, -f2 | sort -g | sed -n 8,9p | awk '{ s += $1 } END { print s / 2 }')"
awk -v m="$median" 'BEGIN { exit !(m > 0.49 && m < 0.52) }' || fail "median trial time $median s, expected ~0.501"
awk -F, 'NR > 2 && ($2 < 0.3 || $2 > 0.7) { print "trial " $1 " took " $2 " s, expected ~0.501"; bad = 1 }
         END { exit bad }' "$WORK/rt/timing.csv" || fail "loop rate"
held="$(named "$t" held_actuations | awk '{ s += $1 } END { print s + 0 }')"
[ "$held" -lt $((16 * 501 / 20)) ] || fail "$held held actuations"
# Learning converged anyway (median of the last four, as in realtime_slow_learner).
first="$(named "$t" e_rms | head -1)"
last="$(named "$t" e_rms | tail -4 | sort -g | sed -n 2,3p | awk '{ s += $1 } END { print s / 2 }')"
awk -v f="$first" -v l="$last" 'BEGIN { exit !(l < 0.5 * f) }' || fail "e_rms $first -> $last (median of the last 4): no convergence"
pass "real time, learner behind a 10 % lossy link ($drops packets dropped): $lagged of 16 trials lagged (max $max_lag), median trial $median s, $held held actuations, e_rms $first -> $last (median of the last 4), run $MH_WALL s"
