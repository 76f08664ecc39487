#!/usr/bin/env bash
# Section 3.4 over DDS with the default experiment (RBF-ILC, L = 101): the fast start of the
# RBF and the lasting improvement of the ILC. RBF-only and ILC-only run in process for the
# comparison (the distributed path equals the in-process one bit for bit, tested elsewhere).
source "$(dirname "$0")/lib.sh"
c="$ITERUM_SOURCE_DIR/configs"
iterum run "$c/ch3_rbf_ilc_pmlm.yaml" --out "$WORK/both" --domain "$ITERUM_DOMAIN" | tee "$WORK/both.log"
iterum run "$c/ch3_rbf_pmlm.yaml" --mode inprocess --out "$WORK/rbf" > /dev/null
iterum run "$c/ch3_ilc_pmlm.yaml" --mode inprocess --out "$WORK/ilc" > /dev/null
row() { sed -n "$(($2 + 1))p" "$WORK/$1/trials.csv"; }
# RBF adapts within trial 1: far below the standard controller (thesis: 11.63 -> 3.2 um e_RMS).
awk -F, -v r="$(row both 1)" 'BEGIN { split(r, a, ","); if (a[3] > 0.5 * 11.63) { print "trial 1 e_rms " a[3]; exit 1 } }' ||
  fail "no fast start"
# At trial 20, RBF-ILC beats both RBF-only and ILC-only on e_MAX and e_RMS.
for other in rbf ilc; do
  awk -v b="$(row both 20)" -v o="$(row $other 20)" 'BEGIN { split(b, x, ","); split(o, y, ",");
    if (!(x[2] < y[2] && x[3] < y[3])) { print "trial 20: rbf_ilc " x[2] "/" x[3] " vs " y[2] "/" y[3]; exit 1 } }' ||
    fail "RBF-ILC does not beat $other-only at trial 20"
done
# Figure 3.12's view of the last trial: x_RBF, x_ILC, feedback, feedforward per sample.
head -1 "$WORK/both/trial_020.csv" | grep -q 'x_ilc_um,x_rbf_um,feedback_V,feedforward_V' || fail "no Figure 3.12 columns"
pass "RBF-ILC: trial 1 $(row both 1 | cut -d, -f2-3), trial 20 $(row both 20 | cut -d, -f2-3) vs RBF-only $(row rbf 20 | cut -d, -f2-3), ILC-only $(row ilc 20 | cut -d, -f2-3)"
