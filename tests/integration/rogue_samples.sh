#!/usr/bin/env bash
# A rogue participant on the run's domain (no DDS Security) injects samples of another
# run, stale, duplicated and future steps, non-finite values, wrong-length trial records
# and bad learning updates. The nodes drop and count every one: the lockstep results are
# bit-identical to a clean run, and the targeted node reports how many it dropped.
source "$(dirname "$0")/lib.sh"
probe="$(dirname "$ITERUM_BIN")/iterum_dds_probe"
[ -x "$probe" ] || fail "no $probe (built with the tests)"
args=(--set experiment.trials=3 --set trajectory.move_time_s=1 --set trajectory.distance_m=0.05 --domain "$ITERUM_DOMAIN")
iterum run "$CONFIG" --mode inprocess --out "$WORK/ref" "${args[@]}" > /dev/null
for kind in other-run stale-step duplicate-step future-trial non-finite wrong-length-record wrong-run-update non-finite-update; do
  case $kind in
    wrong-length-record) target=supervisor ;;
    *-update) target=controller ;;
    *) target=plant ;;
  esac
  "$probe" --domain "$ITERUM_DOMAIN" --inject "$kind" --duration 60 --wait 30 > "$WORK/$kind-probe.out" 2> "$WORK/$kind-probe.err" & p=$!
  iterum run "$CONFIG" --out "$WORK/$kind" "${args[@]}" > "$WORK/$kind.log" 2>&1 || fail "$kind: the run failed: $(tail -8 "$WORK/$kind.log")"
  kill -TERM $p 2> /dev/null || true
  wait $p 2> /dev/null || true
  written="$(grep -o 'written=[0-9]*' "$WORK/$kind-probe.out" | head -1 | cut -d= -f2)"
  [ "${written:-0}" -gt 0 ] || fail "$kind: the probe injected nothing: $(cat "$WORK/$kind-probe.out")"
  for f in trials.csv trial_001.csv trial_002.csv trial_003.csv; do
    cmp "$WORK/ref/$f" "$WORK/$kind/$f" || fail "$kind: $f differs from the clean run"
  done
  dropped="$(grep -o "$(said "$target")dropped [0-9]*" "$WORK/$kind/logs/$target.log" | grep -o '[0-9]*$' || echo 0)"
  [ "${dropped:-0}" -gt 0 ] || fail "$kind: the $target reported no dropped sample: $(tail -3 "$WORK/$kind/logs/$target.log")"
  pass "$kind: $written injected, the $target dropped $dropped, results bit-identical"
done
