#!/usr/bin/env bash
# A drive node written against another vendor is the plant: examples/cyclone_drive (C,
# Cyclone DDS, types from idl/iterum.idl by Cyclone's idlc), written from
# docs/PLANT-PROTOCOL.md, runs a whole distributed learning run of two axes with Iterum's
# Fast DDS supervisor and controller on localhost (plant.type: external): in lockstep the
# same figures run after run, byte for byte; in real time to the end. A run it cannot
# serve (one axis for its two) is refused by name. Without Cyclone DDS the test is
# skipped (exit 77), never passed.
source "$(dirname "$0")/lib.sh"
DRIVE="${CYCLONE_DRIVE_BIN:-$(dirname "$ITERUM_BIN")/cyclone_drive}"
if [ ! -x "$DRIVE" ]; then
  # Configured with Cyclone DDS (ITERUM_CYCLONE_EXAMPLE): the drive must have been built.
  [ "${CYCLONE_DRIVE_EXPECTED:-0}" = 1 ] && fail "no $DRIVE: build the cyclone_drive target"
  echo "SKIP: no Cyclone DDS drive node (examples/cyclone_drive needs cyclonedds-dev and cyclonedds-tools)"
  exit 77
fi
CFG="$ITERUM_SOURCE_DIR/examples/cyclone_drive/drive.yaml"

# run_with_drive NAME CONFIG [drive options] -- [iterum run options]: both, side by side;
# sets run_rc and drive_rc. A drive whose run failed gets 15 s to say so, then is stopped.
run_with_drive() {
  local name="$1" cfg="$2"
  shift 2
  local drive_args=()
  while [ "$1" != "--" ]; do drive_args+=("$1"); shift; done
  shift
  "$ITERUM_BIN" run "$cfg" --out "$WORK/$name" --domain "$ITERUM_DOMAIN" "$@" > "$WORK/$name.log" 2>&1 &
  local run_pid=$!
  "$DRIVE" --domain "$ITERUM_DOMAIN" --join-timeout-s 30 "${drive_args[@]}" > "$WORK/$name.drive.log" 2>&1 &
  local drive_pid=$!
  set +e
  wait "$run_pid"
  run_rc=$?
  for _ in $(seq 150); do kill -0 "$drive_pid" 2> /dev/null || break; sleep 0.1; done
  kill -TERM "$drive_pid" 2> /dev/null
  wait "$drive_pid"
  drive_rc=$?
  set -e
}
show() { echo "--- iterum run:"; cat "$WORK/$1.log"; echo "--- cyclone_drive:"; cat "$WORK/$1.drive.log"; }

# The run completed: both exit 0, every trial recorded, the error falls trial by trial
# (both axes' e_rms), summary.json says completed.
completed() {
  [ "$run_rc" -eq 0 ] && [ "$drive_rc" -eq 0 ] || { show "$1"; fail "$1: iterum run exit $run_rc, cyclone_drive exit $drive_rc"; }
  local d="$WORK/$1"
  [ "$(tail -n +2 "$d/trials.csv" | wc -l)" -eq 5 ] || fail "$1: expected 5 trials in trials.csv"
  grep -q '"status": "completed"' "$d/summary.json" || fail "$1: summary.json: $(grep status "$d/summary.json")"
  grep -q '"trials": 5' "$d/summary.json" || fail "$1: summary.json does not count 5 trials"
  local erms
  erms="$(head -1 "$d/trials.csv" | tr , '\n' | grep -n '^e_rms' | cut -d: -f1 | head -1)"
  [ -n "$erms" ] || fail "$1: no e_rms column in trials.csv"
  column "$d/trials.csv" "$erms" | awk -v name="$1" 'NR > 1 && !($1 < prev) { print name ": e_rms did not fall in trial " NR ": " prev " -> " $1; bad = 1 }
    { prev = $1 } END { exit bad }' >&2 || fail "$1: the error did not fall"
  grep -q "cyclone_drive: joined run" "$WORK/$1.drive.log" || fail "$1: the drive did not say it joined"
}

# 1. Lockstep, twice: the same figures, byte for byte.
run_with_drive lockstep_a "$CFG" --
completed lockstep_a
run_with_drive lockstep_b "$CFG" --
completed lockstep_b
for f in trials.csv trial_001.csv trial_005.csv; do
  cmp "$WORK/lockstep_a/$f" "$WORK/lockstep_b/$f" || fail "lockstep: $f differs between two runs"
done
first="$(column "$WORK/lockstep_a/trials.csv" 3 | head -1)"
last="$(column "$WORK/lockstep_a/trials.csv" 3 | tail -1)"
pass "lockstep with the Cyclone drive, twice byte-identical: e_rms $first -> $last over 5 trials"

# 2. Real time: the drive is the clock master.
run_with_drive realtime "$CFG" --realtime -- --set experiment.timing=realtime
completed realtime
pass "real time with the Cyclone drive: 5 trials; $(grep -o 'loop (measurement -> actuation).*' "$WORK/realtime.drive.log")"

# 3. A run the drive cannot serve is refused by name: one axis for its two.
awk '/^axes:/ { skip = 1 } /^dds:/ { skip = 0 } !skip' "$CFG" > "$WORK/one_axis.yaml"
run_with_drive one_axis "$WORK/one_axis.yaml" --
[ "$run_rc" -ne 0 ] && [ "$drive_rc" -eq 1 ] || { show one_axis; fail "one axis: iterum run exit $run_rc, cyclone_drive exit $drive_rc"; }
grep -q "has 1 axis, this drive serves 2" "$WORK/one_axis.drive.log" || { show one_axis; fail "the drive did not say why"; }
grep -q "this drive serves 2" "$WORK/one_axis.log" || { show one_axis; fail "iterum run did not show the drive's reason"; }
pass "a one-axis run is refused by the two-axis drive: $(grep -o 'run [0-9]* has 1 axis.*' "$WORK/one_axis.drive.log" | head -1)"
