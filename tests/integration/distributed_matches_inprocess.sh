#!/usr/bin/env bash
# The project's correctness oracle: lockstep over DDS (three processes) is bit-identical
# to the in-process run, per-trial figures and per-sample CSVs alike.
source "$(dirname "$0")/lib.sh"
args=(--set experiment.trials=3 --domain "$ITERUM_DOMAIN")
iterum run "$CONFIG" --mode inprocess --out "$WORK/in" "${args[@]}" > "$WORK/in.log"
iterum run "$CONFIG" --out "$WORK/dist" "${args[@]}" > "$WORK/dist.log"
for f in trials.csv trial_001.csv trial_002.csv trial_003.csv config.yaml; do
  cmp "$WORK/in/$f" "$WORK/dist/$f" || fail "$f differs between inprocess and distributed"
done
# summary.json: identical but for the mode and the wall time
strip() { grep -v -e '"mode"' -e '"wall_time_s"' "$1"; }
diff <(strip "$WORK/in/summary.json") <(strip "$WORK/dist/summary.json") || fail "summary.json figures differ"
grep -q '"mode": "distributed"' "$WORK/dist/summary.json" || fail "distributed summary does not say so"
[ "$(tail -n +2 "$WORK/in/trials.csv" | wc -l)" -eq 3 ] || fail "expected 3 trials"
[ "$(wc -l < "$WORK/dist/trial_001.csv")" -eq 15002 ] || fail "expected 15001 samples + header"
pass "distributed == inprocess, bit for bit ($(tail -1 "$WORK/dist/trials.csv"))"
