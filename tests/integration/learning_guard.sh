#!/usr/bin/env bash
# Chapter 5's usual RC diverges (iterum refuses it without --allow-divergent). Run anyway,
# over DDS, the supervisor's learning guard stops it at 1.5x trial 1's e_RMS: the error
# stays bounded, the run completes and reports the event; without the guard it grows on.
source "$(dirname "$0")/lib.sh"
cfg="$ITERUM_SOURCE_DIR/configs/ch5_rc_usual_delay.yaml"
iterum run "$cfg" --domain "$ITERUM_DOMAIN" > "$WORK/refused.log" 2>&1 && fail "a divergent law ran without --allow-divergent"
iterum run "$cfg" --allow-divergent --out "$WORK/guarded" --domain "$ITERUM_DOMAIN" --set experiment.trials=50 \
  --set learning.guard.max_error_growth=1.5 > "$WORK/guarded.log" 2>&1 || fail "guarded run failed: $(tail -5 "$WORK/guarded.log")"
iterum run "$cfg" --allow-divergent --mode inprocess --out "$WORK/free" --set experiment.trials=50 \
  --set learning.guard.max_error_growth=1e9 > /dev/null 2>&1
t="$WORK/guarded/trials.csv"
first="$(column "$t" 3 | head -1)"
worst="$(column "$t" 3 | sort -g | tail -1)"
free_last="$(column "$WORK/free/trials.csv" 3 | tail -1)"
awk -v w="$worst" -v f="$first" 'BEGIN { exit !(w < 1.6 * f) }' || fail "guarded e_RMS reached $worst (first $first)"
awk -v l="$free_last" -v f="$first" 'BEGIN { exit !(l > 2.5 * f) }' || fail "the unguarded law did not diverge ($free_last)"
grep -q '"rejected_updates": 1' "$WORK/guarded/summary.json" || fail "guard event not in summary.json"
grep -q "^learning guard: trial [0-9]*: e_RMS grew to .* learning stops" "$WORK/guarded.log" || fail "guard event not shown: $(cat "$WORK/guarded.log")"
pass "guard stopped the usual RC at $(grep -o 'trial [0-9]*: e_RMS grew to [0-9.]* times' "$WORK/guarded.log"); worst e_RMS $worst vs first $first; unguarded trial 50: $free_last"
