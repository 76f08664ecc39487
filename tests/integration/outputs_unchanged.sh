#!/usr/bin/env bash
# No behaviour change (the architecture issue): every shipped config, run in full in
# process, writes trials.csv and trial_NNN.csv byte for byte as recorded in
# tests/golden/outputs.sha256. The digests were taken from the tree before the redesign
# (commit 0a6421c). A change that is meant to alter results regenerates them with
#   ITERUM_GOLDEN_UPDATE=1 ctest -R outputs_unchanged
# and says why in its commit. No DDS: in-process runs only (the distributed path is held
# to the in-process one by distributed_matches_inprocess).
source "$(dirname "$0")/lib.sh"
GOLDEN="$ITERUM_SOURCE_DIR/tests/golden/outputs.sha256"
cd "$ITERUM_SOURCE_DIR"
for cfg in configs/*.yaml; do
  name="$(basename "$cfg" .yaml)"
  sub=run extra=()
  grep -q '^ *task: identify_ripple' "$cfg" && sub=identify
  grep -q '^ *task: tune_pid' "$cfg" && sub=tune
  [ "$name" = ch5_rc_usual_delay ] && extra=(--allow-divergent)  # it diverges: that is its point
  iterum "$sub" "$cfg" --mode inprocess --out "$WORK/$name" "${extra[@]}" > "$WORK/$name.log" 2>&1 ||
    { tail -5 "$WORK/$name.log" >&2; fail "$name: exit $?"; }
done
cd "$WORK"
if [ "${ITERUM_GOLDEN_UPDATE:-0}" = 1 ]; then
  find . \( -name trials.csv -o -name 'trial_[0-9]*.csv' \) | LC_ALL=C sort | xargs sha256sum > "$GOLDEN"
  pass "rewrote $GOLDEN ($(wc -l < "$GOLDEN") files)"
  exit 0
fi
expected="$(wc -l < "$GOLDEN")"
found="$(find . \( -name trials.csv -o -name 'trial_[0-9]*.csv' \) | wc -l)"
[ "$found" -eq "$expected" ] || fail "$found result files, expected $expected"
sha256sum --quiet -c "$GOLDEN" >&2 || fail "results differ from tests/golden/outputs.sha256 (files above)"
pass "$expected result files of $(ls "$ITERUM_SOURCE_DIR"/configs/*.yaml | wc -l) configs byte-identical"
