#!/usr/bin/env bash
# Section 3.4.2 over DDS, as shipped: trial 1 (standard controller) within 20 % of the
# thesis (e_MAX = 20.49 um, e_RMS = 11.63 um), and e_RMS falling every trial for 20 trials.
source "$(dirname "$0")/lib.sh"
iterum run "$CONFIG" --out "$WORK/run" --domain "$ITERUM_DOMAIN" | tee "$WORK/run.log"
t="$WORK/run/trials.csv"
head -1 "$t" | grep -q '^trial,e_max_um,e_rms_um' || fail "trials.csv header: $(head -1 "$t")"
[ "$(tail -n +2 "$t" | wc -l)" -eq 20 ] || fail "expected 20 trials"
[ "$(ls "$WORK/run"/trial_*.csv | wc -l)" -eq 20 ] || fail "expected 20 per-sample files"
awk -F, 'NR == 2 {
  if ($2 < 0.8 * 20.49 || $2 > 1.2 * 20.49) { print "trial 1 e_max " $2 " not within 20% of 20.49"; exit 1 }
  if ($3 < 0.8 * 11.63 || $3 > 1.2 * 11.63) { print "trial 1 e_rms " $3 " not within 20% of 11.63"; exit 1 }
}
NR > 2 && $3 >= prev { print "e_rms did not fall at trial " $1 ": " $3 " >= " prev; exit 1 }
NR > 1 { prev = $3 }' "$t" || fail "thesis trend"
grep -q "^trial 1/20  e_max = 17.55.. µm  e_rms = 10.79.. µm  elapsed " "$WORK/run.log" || fail "no plain per-trial line printed (stdout is not a terminal)"
grep -q "trial   1/20  e_max = " "$WORK/run/logs/supervisor.log" || fail "supervisor log has no per-trial line"
pass "ch3 ILC-only: $(sed -n 2p "$t" | cut -d, -f1-3) ... $(tail -1 "$t" | cut -d, -f1-3)"
