#!/usr/bin/env bash
# The H-gantry with a plant node per axis (dds.plant_nodes: per_axis, one per drive): (1) in
# lockstep, bit-identical to --mode inprocess and to one plant node for the gantry; (2) in
# real time, it keeps its rate and the controller reports the skew between the two axes'
# measurements of a step; (3) an axis node killed mid-run fails the run by its name, and
# every other node stops.
source "$(dirname "$0")/lib.sh"
CFG="$ITERUM_SOURCE_DIR/configs/gantry_cross_coupled_ilc.yaml"
short=(--set experiment.trials=3 --set trajectory.move_time_s=0.5)
strip() {  # summary.json but for what differs by nature (as distributed_matches_inprocess.sh)
  /usr/bin/python3 -c 'import json, sys
j = json.load(open(sys.argv[1]))
for k in ("mode", "wall_time_s", "config_file", "foreign_writers", "dropped_samples"): j.pop(k, None)
print(json.dumps(j, indent=2))' "$1"
}

# (1) three ways, one answer
iterum run "$CFG" --mode inprocess --out "$WORK/in" "${short[@]}" > "$WORK/in.log" 2>&1 || fail "inprocess run"
iterum run "$CFG" --out "$WORK/one" "${short[@]}" --domain "$ITERUM_DOMAIN" > "$WORK/one.log" 2>&1 || fail "one plant node"
iterum run "$CFG" --out "$WORK/per" "${short[@]}" --set dds.plant_nodes=per_axis --domain "$ITERUM_DOMAIN" \
  > "$WORK/per.log" 2>&1 || { cat "$WORK/per.log"; fail "a plant node per axis"; }
[ -f "$WORK/per/logs/plant-y1.log" ] && [ -f "$WORK/per/logs/plant-y2.log" ] && [ ! -f "$WORK/per/logs/plant.log" ] ||
  fail "expected the nodes plant-y1 and plant-y2, not one plant node"
[ "$(tail -n +2 "$WORK/in/trials.csv" | wc -l)" -eq 3 ] || fail "expected 3 trials"
for run in one per; do
  for f in trials.csv trial_001.csv trial_002.csv trial_003.csv; do
    cmp "$WORK/in/$f" "$WORK/$run/$f" || fail "$f differs between inprocess and $run"
  done
  diff <(strip "$WORK/in/summary.json") <(strip "$WORK/$run/summary.json") || fail "$run: summary.json differs"
done
grep -q 'iterum controller: axis skew (one step.s measurements from 2 plant nodes' "$WORK/per.log" ||
  fail "no axis skew line in lockstep"
grep -q 'axis skew' "$WORK/one.log" && fail "one plant node has no skew to report"
pass "lockstep: inprocess == one plant node == a node per axis, bit for bit ($(tail -1 "$WORK/per/trials.csv"))"

# (2) real time, 1 kHz, 0.5 s trials: both axes' clocks start at the controller's time
iterum run "$CFG" --out "$WORK/rt" --set experiment.trials=3 --set trajectory.move_time_s=0.25 \
  --set experiment.sample_time_s=0.001 --set experiment.timing=realtime --set dds.plant_nodes=per_axis \
  --domain "$ITERUM_DOMAIN" > "$WORK/rt.log" 2>&1 || { cat "$WORK/rt.log"; fail "real-time run per axis"; }
held="$(realtime_rate_kept "$WORK/rt" 3 2)"  # two plant nodes
skew="$(grep -o 'axis skew (.*over 1503 steps' "$WORK/rt.log")" || fail "no axis skew line over the run's 1503 steps"
for n in plant-y1 plant-y2; do
  grep -q "$(said "$n")clock started at the controller's common start time" "$WORK/rt/logs/$n.log" ||
    fail "$n did not start its clock at the common time"
done
pass "real time per axis: rate kept, $held held; $skew"

# (3) an axis node killed mid-run: blamed by name, the others stop
iterum run "$CFG" --out "$WORK/kill" --set experiment.trials=20 --set dds.plant_nodes=per_axis \
  --domain "$ITERUM_DOMAIN" > "$WORK/kill.log" 2>&1 &
run_pid=$!
wait_trials "$WORK/kill" 1
victim="$(pgrep -f -- "^$ITERUM_BIN_RE node plant .*--axis y2 .*--domain $ITERUM_DOMAIN( |\$)")" || fail "no plant-y2 node"
kill -KILL $victim
set +e
wait "$run_pid"
rc=$?
set -e
[ "$rc" -ne 0 ] || fail "the run succeeded without plant-y2"
grep -q 'iterum: failed: plant-y2 died (signal 9)' "$WORK/kill.log" || { cat "$WORK/kill.log"; fail "the verdict does not name plant-y2"; }
grep -q '"status": "failed: plant-y2 died (signal 9)"' "$WORK/kill/summary.json" || fail "summary.json does not name plant-y2"
[ -z "$(nodes_alive)" ] || fail "nodes outlived the run: $(nodes_alive)"
[ "$(tail -n +2 "$WORK/kill/trials.csv" | wc -l)" -lt 20 ] || fail "the run went on"
pass "a dead axis node: $(grep -o 'failed: plant-y2 died (signal 9)' "$WORK/kill.log" | head -1); every node stopped"
