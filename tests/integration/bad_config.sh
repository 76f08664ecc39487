#!/usr/bin/env bash
# Bad input: one clear message naming file, line and key; exit status 2; no output.
source "$(dirname "$0")/lib.sh"

# case NAME SED-EXPRESSION EXPECTED-KEY-AND-TEXT
check_case() {
  local name="$1" expr="$2" expect="$3"
  local cfg="$WORK/$name.yaml" out="$WORK/out-$name"
  sed -e "$expr" "$CONFIG" > "$cfg"
  cmp -s "$cfg" "$CONFIG" && fail "$name: the substitution changed nothing"
  set +e
  iterum run "$cfg" --out "$out" --domain "$ITERUM_DOMAIN" > "$WORK/$name.out" 2> "$WORK/$name.err"
  local rc=$?
  set -e
  [ $rc -eq 2 ] || fail "$name: exit status $rc, expected 2 ($(cat "$WORK/$name.err"))"
  [ ! -e "$out" ] || fail "$name: an output directory was created"
  local line
  line="$(grep -n -m1 -- "$4" "$cfg" | cut -d: -f1)"
  grep -q -- "$name.yaml:$line: $expect" "$WORK/$name.err" ||
    fail "$name: message does not name file:line:key: $(cat "$WORK/$name.err") (expected $name.yaml:$line: $expect)"
  [ "$(wc -l < "$WORK/$name.err")" -eq 1 ] || fail "$name: more than one line: $(cat "$WORK/$name.err")"
  pass "$name: $(cat "$WORK/$name.err")"
}

check_case unknown_key 's/^  mass_kg: 5.4/  mass_kg: 5.4\n  mass_gk: 5/' "plant.mass_gk: unknown key" "mass_gk"
check_case wrong_type 's/^  gain: 0.15 /  gain: high /' "learning.gain: expected a number" "gain: high"
check_case missing_value 's/^  kp_V_per_um: 0.15 .*$//' "controller.kp_V_per_um: required value is missing" "^controller:"
check_case nonpositive_sample_time 's/sample_time_s: 0.0005/sample_time_s: 0/' "experiment.sample_time_s: must be positive" "sample_time_s: 0 "
check_case zero_trials 's/trials: 20 /trials: 0 /' "experiment.trials: must be between" "trials: 0 "
# The second of two equal keys is refused (yaml-cpp would keep the first silently).
check_case duplicate_key 's/^  kp_V_per_um: 0.15 .*$/&\n  kp_V_per_um: 99/' "controller.kp_V_per_um: duplicated key (first at line" "kp_V_per_um: 99"
# A trial that is not a whole number of samples (6.0003 s at 0.5 ms) is refused, not rounded.
check_case period_between_samples 's/move_time_s: 3 /move_time_s: 3.00015 /' "trajectory.move_time_s: the trial (6.0003 s) is not a whole number of samples of 0.0005 s: the nearest valid values are 3 and 3.00025" "move_time_s: 3.00015"
check_case trajectory_beyond_travel 's/distance_m: 0.3 /distance_m: 2.5 /' "trajectory.distance_m: the move" "distance_m: 2.5"

# A node refuses a bad config the same way.
sed -e 's/trials: 20 /trials: 0 /' "$CONFIG" > "$WORK/node.yaml"
set +e
iterum node plant --config "$WORK/node.yaml" --domain "$ITERUM_DOMAIN" 2> "$WORK/node.err"
rc=$?
set -e
[ $rc -eq 2 ] || fail "node with a bad config: exit status $rc"
grep -q "experiment.trials" "$WORK/node.err" || fail "node: $(cat "$WORK/node.err")"
# A file that does not exist.
set +e
iterum run "$WORK/nope.yaml" --out "$WORK/out-nope" 2> "$WORK/nope.err"
rc=$?
set -e
[ $rc -eq 2 ] && [ ! -e "$WORK/out-nope" ] || fail "missing file: exit $rc"
pass "node and missing-file cases"

# A bad --set value is named as given, not as a line of the file; a directory and a FIFO
# (which would block a read) are named as what they are.
set +e
iterum run "$CONFIG" --set experiment.trials=-3 --out "$WORK/out-set" --domain "$ITERUM_DOMAIN" 2> "$WORK/set.err"
rc=$?
iterum run "$ITERUM_SOURCE_DIR/configs" --out "$WORK/out-dir" 2> "$WORK/dir.err"
drc=$?
mkfifo "$WORK/fifo.yaml"
iterum run "$WORK/fifo.yaml" --out "$WORK/out-fifo" 2> "$WORK/fifo.err" &
pid=$!
( sleep 20; kill "$pid" ) > /dev/null 2>&1 &  # a read of the FIFO would block: the test must not
watchdog=$!
wait "$pid"
frc=$?
kill "$watchdog" 2> /dev/null
set -e
[ $rc -eq 2 ] && [ ! -e "$WORK/out-set" ] && grep -q "(--set experiment.trials=-3): must be between" "$WORK/set.err" ||
  fail "--set: exit $rc: $(cat "$WORK/set.err")"
[ $drc -eq 2 ] && grep -q "configs: is a directory" "$WORK/dir.err" || fail "directory: exit $drc: $(cat "$WORK/dir.err")"
[ $frc -eq 2 ] && grep -q "fifo.yaml: not a regular file" "$WORK/fifo.err" || fail "fifo: exit $frc: $(cat "$WORK/fifo.err")"
pass "--set, directory and FIFO cases"

# A learning law whose convergence condition fails is refused (exit 2, nothing written),
# unless --allow-divergent; iterum check prints the figures and exits 1.
usual="$ITERUM_SOURCE_DIR/configs/ch5_rc_usual_delay.yaml"
set +e
iterum run "$usual" --out "$WORK/out-usual" --mode inprocess 2> "$WORK/usual.err"
rc=$?
iterum check "$usual" > "$WORK/check.out"
crc=$?
set -e
[ $rc -eq 2 ] && [ ! -e "$WORK/out-usual" ] || fail "divergent law: exit $rc: $(cat "$WORK/usual.err")"
grep -q "does NOT converge" "$WORK/usual.err" || fail "no reason given: $(cat "$WORK/usual.err")"
[ $crc -eq 1 ] && grep -q "two-cycle factor" "$WORK/check.out" || fail "iterum check: exit $crc"
iterum run "$usual" --out "$WORK/out-allowed" --mode inprocess --allow-divergent --set experiment.trials=3 > /dev/null
[ -f "$WORK/out-allowed/trials.csv" ] || fail "--allow-divergent did not run"
pass "divergent law refused; iterum check exits 1; --allow-divergent runs it"
