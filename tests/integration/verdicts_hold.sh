#!/usr/bin/env bash
# The convergence verdict is true for the run a user makes (issue "verdicts that mean what
# they say"): gain 3 on chapter 3's ILC is refused even where asymptotic convergence is
# accepted, with a reason and a suggestion; the thesis' unfiltered law runs only because its
# config accepts asymptotic convergence; the filtered ILC the check calls monotonic never
# grows e_RMS over 300 trials (nor do the flexible-drive laws); the usual RC the check calls divergent grows.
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

# The laws beyond the thesis on the flexible drive, each called monotonic by iterum check,
# over 300 trials (the model-free law 300 learning trials: 1 + 3 x 299): e_RMS never above the
# trial before (learning trials only) beyond rounding: no noise, no friction here, and the
# check is made on the loop's exact linear part (the force limit is never reached).
monotonic_over() {  # name, trials
  local cfg="configs/$1.yaml"
  iterum check "$cfg" --set experiment.trials="$2" > "$WORK/$1.check" || fail "iterum check refused $1"
  grep -q "verdict: monotonic" "$WORK/$1.check" || fail "$1 not monotonic: $(cat "$WORK/$1.check")"
  iterum run "$cfg" --set experiment.trials="$2" --mode inprocess --out "$WORK/$1" > "$WORK/$1.log" 2>&1 ||
    fail "$1 run: $(tail -5 "$WORK/$1.log")"
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "rollout") rc = i; next }
           rc && $rc != "learn" { next }
           n++ == 0 { first = $3 }
           n > 1 && $3 > prev * (1 + 1e-9) + 1e-12 * first { print "trial " $1 ": e_rms " $3 " > " prev; bad = 1 }
           { prev = $3 } END { exit bad }' "$WORK/$1/trials.csv" >&2 || fail "$1: the monotonic law's e_RMS grew"
  pass "$1 monotonic over $2 trials: e_RMS $(awk -F, 'NR == 2 { print $3 }' "$WORK/$1/trials.csv") -> $(awk -F, 'END { print $3 }' "$WORK/$1/trials.csv") um"
}
monotonic_over flex_filtered_ilc 300
monotonic_over flex_gradient_ilc 300
monotonic_over flex_norm_optimal_ilc 300
# The ram of chapter 6 (the plant's own or the identified model): every law there called monotonic.
monotonic_over ch6_gradient_ilc_none 300
monotonic_over ch6_gradient_ilc_model_error 300
monotonic_over ch6_norm_optimal_ilc_none 300
monotonic_over ch6_model_inverse_ilc_none 300

# The model-free law measures the real loop, not the check's model: within 1e-3 of 1 the
# check claims asymptotic convergence only (the config accepts it), and over 300 learning
# trials (1 + 3 x 299) the learning trials' e_RMS stays within the guard's bound and ends
# below 1 % of trial 1's. (It is not monotonic there: measured, it rose by 6e-5 of itself
# around iteration 190; the count of rises is printed.)
mf=(configs/flex_model_free_ilc.yaml --set experiment.trials=898)
iterum check "${mf[@]}" > "$WORK/mf.check" || fail "iterum check refused the model-free ILC: $(cat "$WORK/mf.check")"
grep -q "verdict: asymptotic only" "$WORK/mf.check" || fail "model-free verdict: $(cat "$WORK/mf.check")"
iterum run "${mf[@]}" --mode inprocess --out "$WORK/mf" > "$WORK/mf.log" 2>&1 || fail "model-free run: $(tail -5 "$WORK/mf.log")"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "rollout") rc = i; next }
         $rc != "learn" { next }
         n++ == 0 { first = $3 }
         $3 > 10 * first { print "trial " $1 ": e_rms " $3 " beyond the guard bound"; bad = 1 }
         n > 1 && $3 > prev { rose++ }
         { prev = $3 }
         END { if (n != 300 || prev > 0.01 * first) bad = 1; printf "%d learning trials, %d rises, %g -> %g\n", n, rose, first, prev; exit bad }' \
  "$WORK/mf/trials.csv" > "$WORK/mf.summary" || fail "model-free: $(cat "$WORK/mf.summary")"
pass "flex_model_free_ilc asymptotic as claimed: $(cat "$WORK/mf.summary")"
