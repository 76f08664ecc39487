#!/usr/bin/env bash
# The convergence verdict is true for the run a user makes (issue "verdicts that mean what
# they say"): gain 3 on chapter 3's ILC is refused even where asymptotic convergence is
# accepted, with a reason and a suggestion; the thesis' unfiltered law runs only because its
# config accepts asymptotic convergence; the filtered ILC the check calls monotonic never
# grows e_RMS over 300 trials; the usual RC the check calls divergent grows.
source "$(dirname "$0")/lib.sh"
cd "$ITERUM_SOURCE_DIR"
ch3=configs/ch3_ilc_pmlm.yaml

# Gain 3: 3.24 per trial at the worst frequency; refused with why and what would do.
iterum check "$ch3" --set learning.gain=3 > "$WORK/g3.check" && fail "iterum check passed gain 3"
grep -q "verdict: asymptotic only" "$WORK/g3.check" || fail "gain 3 verdict: $(cat "$WORK/g3.check")"
rc=0; iterum run "$ch3" --mode inprocess --out "$WORK/g3" --set learning.gain=3 > "$WORK/g3.log" 2>&1 || rc=$?
[ "$rc" -eq 2 ] || fail "gain 3: exit $rc, expected 2"
grep -q "beyond the learning guard's bound 10, although learning.accept is asymptotic" "$WORK/g3.log" ||
  fail "no reason: $(cat "$WORK/g3.log")"
grep -q "Q-filter of cutoff below" "$WORK/g3.log" || fail "no suggestion: $(cat "$WORK/g3.log")"
[ ! -e "$WORK/g3/trials.csv" ] || fail "a refused run wrote results"
pass "gain 3 refused (exit 2) with the reason and a Q-filter suggestion"

# The thesis config without its accept: asymptotic is refused; with it, it runs.
rc=0; iterum run "$ch3" --mode inprocess --out "$WORK/strict" --set learning.accept=monotonic --set experiment.trials=1 \
  > "$WORK/strict.log" 2>&1 || rc=$?
[ "$rc" -eq 2 ] && grep -q "learning.accept: asymptotic runs it" "$WORK/strict.log" || fail "strict: exit $rc $(cat "$WORK/strict.log")"
pass "asymptotic only refused unless the config accepts it"

# Monotonic: the filtered ILC, 300 trials at 1 kHz (the check is re-made for this h).
filtered=(configs/ch3_filtered_ilc_pmlm.yaml --set experiment.sample_time_s=0.001 --set experiment.trials=300)
iterum check "${filtered[@]}" > "$WORK/filtered.check" || fail "iterum check refused the filtered ILC"
grep -q "verdict: monotonic" "$WORK/filtered.check" || fail "filtered ILC not monotonic: $(cat "$WORK/filtered.check")"
iterum run "${filtered[@]}" --mode inprocess --out "$WORK/filtered" > "$WORK/filtered.log" 2>&1 ||
  fail "filtered run: $(tail -5 "$WORK/filtered.log")"
# e_RMS never above the trial before, but for what the check leaves out: it is made on the
# loop's linear part, and the PMLM's friction and ripple keep a floor of about 1 % of trial
# 1's e_RMS (0.1 um) where the error wanders (measured: the first rise is at trial 36,
# 0.104 um; trials 150-300 stay below 0.02 um). No sensor noise in this plant.
awk -F, 'NR == 2 { floor = 0.01 * $3 }
         NR > 2 && $3 > prev * (1 + 1e-6) && $3 > floor { print "trial " $1 ": e_rms " $3 " > " prev; bad = 1 }
         NR > 1 { prev = $3 } END { exit bad }' "$WORK/filtered/trials.csv" >&2 || fail "the monotonic law's e_RMS grew"
# (awk, not column | head: head's early exit is a SIGPIPE that pipefail would count as a failure)
first="$(awk -F, 'NR == 2 { print $3 }' "$WORK/filtered/trials.csv")"; last="$(awk -F, 'END { print $3 }' "$WORK/filtered/trials.csv")"
pass "filtered ILC monotonic over 300 trials: e_RMS $first -> $last um"

# Divergent: the usual RC grows over 300 periods (guard off).
iterum check configs/ch5_rc_usual_delay.yaml > "$WORK/usual.check" && fail "iterum check passed a divergent law"
grep -q "verdict: divergent" "$WORK/usual.check" || fail "usual RC not divergent: $(cat "$WORK/usual.check")"
iterum run configs/ch5_rc_usual_delay.yaml --mode inprocess --allow-divergent --out "$WORK/usual" \
  --set experiment.trials=300 --set learning.guard.max_error_growth=1e12 > "$WORK/usual.log" 2>&1 ||
  fail "usual RC run: $(tail -5 "$WORK/usual.log")"
first="$(awk -F, 'NR == 2 { print $3 }' "$WORK/usual/trials.csv")"; last="$(awk -F, 'END { print $3 }' "$WORK/usual/trials.csv")"
awk -v a="$first" -v b="$last" 'BEGIN { exit !(b > 10 * a) }' || fail "divergent law did not grow: $first -> $last"
pass "divergent usual RC grows: e_RMS $first -> $last over 300 periods"
