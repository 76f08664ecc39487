#!/usr/bin/env bash
# A drive node written against another vendor is the plant: examples/cyclone_drive (C,
# Cyclone DDS, types from idl/iterum.idl by Cyclone's idlc), written from
# docs/PLANT-PROTOCOL.md, runs whole distributed learning runs of two axes with Iterum's
# Fast DDS supervisor and controller on localhost (plant.type: external): (1) in lockstep,
# twice, the same figures byte for byte; (2) in real time, to the end at its rate; (3) a
# run it cannot serve (one axis for its two) is refused by name; (4) a dead controller or
# an interrupted run sends it to its safe state; (5) its traffic stays on loopback.
# Without Cyclone DDS the test is skipped (exit 77), never passed.
source "$(dirname "$0")/lib.sh"
DRIVE="${CYCLONE_DRIVE_BIN:-$(dirname "$ITERUM_BIN")/cyclone_drive}"
if [ ! -x "$DRIVE" ]; then
  # Configured with Cyclone DDS (ITERUM_CYCLONE_EXAMPLE): the drive must have been built.
  [ "${CYCLONE_DRIVE_EXPECTED:-0}" = 1 ] && fail "no $DRIVE: build the cyclone_drive target"
  echo "SKIP: no Cyclone DDS drive node (examples/cyclone_drive needs cyclonedds-dev and cyclonedds-tools)"
  rm -rf "$WORK"
  exit 77
fi
CFG="$ITERUM_SOURCE_DIR/examples/cyclone_drive/drive.yaml"

# run_with_drive NAME CONFIG [drive options] -- [iterum run options]: both, side by side
# (in the network namespace in_ns names, if any); sets run_rc and drive_rc. A drive whose
# run failed gets 15 s to say so, then is stopped.
in_ns=()
run_with_drive() {
  local name="$1" cfg="$2"
  shift 2
  local drive_args=()
  while [ "$1" != "--" ]; do drive_args+=("$1"); shift; done
  shift
  "${in_ns[@]}" "$ITERUM_BIN" run "$cfg" --out "$WORK/$name" --domain "$ITERUM_DOMAIN" "$@" > "$WORK/$name.log" 2>&1 &
  local run_pid=$!
  "${in_ns[@]}" "$DRIVE" --domain "$ITERUM_DOMAIN" --join-timeout-s 30 "${drive_args[@]}" > "$WORK/$name.drive.log" 2>&1 &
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

# completed NAME [learned]: both exit 0, every trial recorded, summary.json says complete;
# learned: the error (e_rms over both axes and each axis' own) falls trial by trial.
completed() {
  [ "$run_rc" -eq 0 ] && [ "$drive_rc" -eq 0 ] || { show "$1"; fail "$1: iterum run exit $run_rc, cyclone_drive exit $drive_rc"; }
  local d="$WORK/$1"
  [ "$(tail -n +2 "$d/trials.csv" | wc -l)" -eq 5 ] || fail "$1: expected 5 trials in trials.csv"
  grep -q '"status": "complete"' "$d/summary.json" || fail "$1: summary.json: $(grep status "$d/summary.json")"
  grep -q '"trials_completed": 5' "$d/summary.json" || fail "$1: summary.json does not count 5 trials"
  grep -q "cyclone_drive: joined run" "$WORK/$1.drive.log" || fail "$1: the drive did not say it joined"
  [ "${2:-}" = learned ] || return 0
  local cols col
  cols="$(head -1 "$d/trials.csv" | tr , '\n' | grep -n '^e_rms' | cut -d: -f1)"
  [ "$(echo "$cols" | wc -w)" -eq 3 ] || fail "$1: expected e_rms over both axes and each axis' own in trials.csv"
  for col in $cols; do
    column "$d/trials.csv" "$col" | awk -v name="$1" -v col="$col" \
      'NR > 1 && !($1 < prev) { print name ": e_rms (column " col ") did not fall in trial " NR ": " prev " -> " $1; bad = 1 }
       { prev = $1 } END { exit bad }' >&2 || fail "$1: the error did not fall"
  done
}

# 1. Lockstep, twice: the same figures, byte for byte.
run_with_drive lockstep_a "$CFG" --
completed lockstep_a learned
run_with_drive lockstep_b "$CFG" --
completed lockstep_b learned
for f in trials.csv trial_001.csv trial_005.csv; do
  cmp "$WORK/lockstep_a/$f" "$WORK/lockstep_b/$f" || fail "lockstep: $f differs between two runs"
done
first="$(column "$WORK/lockstep_a/trials.csv" 3 | head -1)"
last="$(column "$WORK/lockstep_a/trials.csv" 3 | tail -1)"
pass "lockstep with the Cyclone drive, twice byte-identical: e_rms $first -> $last over 5 trials"

# 2. Real time: the drive is the clock master (SCHED_FIFO where permitted). Completion, and
# the rate kept (each 1 s trial 0.9-1.2 s of wall time); learning is not judged here: on a
# loaded machine late actuations may keep a trial from being learned from.
run_with_drive realtime "$CFG" --realtime -- --set experiment.timing=realtime
completed realtime
awk -F, 'NR > 1 && ($2 < 0.9 || $2 > 1.2) { print "real time: trial " $1 " took " $2 " s, expected ~1.0"; bad = 1 }
         END { exit bad }' "$WORK/realtime/timing.csv" >&2 || fail "real time: loop rate"
held="$(column "$WORK/realtime/trials.csv" 5 | awk '{ s += $1 } END { print s + 0 }')"
pass "real time with the Cyclone drive: 5 trials at 500 Hz, $held of 2505 actuations held; e_rms $(column "$WORK/realtime/trials.csv" 3 | head -1) -> $(column "$WORK/realtime/trials.csv" 3 | tail -1); $(grep -o 'loop (measurement -> actuation)[^;]*' "$WORK/realtime.drive.log" | head -1)"

# 3. A run the drive cannot serve is refused by name: one axis for its two.
awk '/^axes:/ { skip = 1 } /^dds:/ { skip = 0 } !skip' "$CFG" > "$WORK/one_axis.yaml"
run_with_drive one_axis "$WORK/one_axis.yaml" --
[ "$run_rc" -ne 0 ] && [ "$drive_rc" -eq 1 ] || { show one_axis; fail "one axis: iterum run exit $run_rc, cyclone_drive exit $drive_rc"; }
grep -q "has 1 axis, this drive serves 2" "$WORK/one_axis.drive.log" || { show one_axis; fail "the drive did not say why"; }
grep -q "this drive serves 2" "$WORK/one_axis.log" || { show one_axis; fail "iterum run did not show the drive's reason"; }
pass "a one-axis run is refused by the two-axis drive: $(grep -o 'run [0-9]* has 1 axis.*' "$WORK/one_axis.drive.log" | head -1)"

# 4. The controller dies mid-run: the drive holds, and after its stall timeout goes to its
# safe state and says why (docs/PLANT-PROTOCOL.md section 4).
"$ITERUM_BIN" run "$CFG" --out "$WORK/controller_dies" --domain "$ITERUM_DOMAIN" --set experiment.trials=200 \
  --set dds.stall_timeout_s=2 > "$WORK/controller_dies.log" 2>&1 &
run_pid=$!
"$DRIVE" --domain "$ITERUM_DOMAIN" --join-timeout-s 30 --stall-timeout-s 2 > "$WORK/controller_dies.drive.log" 2>&1 &
drive_pid=$!
for _ in $(seq 300); do grep -q "^trial 3/200" "$WORK/controller_dies.log" && break; sleep 0.05; done
controller="$(own_pids controller)"
[ -n "$controller" ] || fail "controller node not found"
kill -KILL "$controller"
set +e
wait "$run_pid"
wait "$drive_pid"
drive_rc=$?
set -e
[ "$drive_rc" -eq 1 ] || { show controller_dies; fail "controller died: cyclone_drive exit $drive_rc"; }
grep -q "within 2 s: controller presumed dead, input set to zero (safe state)" "$WORK/controller_dies.drive.log" ||
  { show controller_dies; fail "the drive did not go to its safe state"; }
pass "controller killed: $(grep -o 'no actuation from the controller.*' "$WORK/controller_dies.drive.log")"

# An interrupted run sends no RUN_STOP: the drive sees the controller's actuation writer
# leave and goes to its safe state at once, not after its stall timeout.
"$ITERUM_BIN" run "$CFG" --out "$WORK/interrupted" --domain "$ITERUM_DOMAIN" --set experiment.trials=200 \
  > "$WORK/interrupted.log" 2>&1 &
run_pid=$!
"$DRIVE" --domain "$ITERUM_DOMAIN" --join-timeout-s 30 > "$WORK/interrupted.drive.log" 2>&1 &
drive_pid=$!
for _ in $(seq 300); do grep -q "^trial 3/200" "$WORK/interrupted.log" && break; sleep 0.05; done
kill -INT "$run_pid"
set +e
wait "$run_pid"
SECONDS=0
wait "$drive_pid"
drive_rc=$?
set -e
[ "$drive_rc" -eq 1 ] && [ "$SECONDS" -le 5 ] || { show interrupted; fail "interrupted: cyclone_drive exit $drive_rc after $SECONDS s"; }
grep -q "the controller left the run .*(safe state)" "$WORK/interrupted.drive.log" || { show interrupted; fail "interrupted: no safe state"; }
pass "run interrupted: $(grep -o 'the controller left the run.*' "$WORK/interrupted.drive.log") (within ${SECONDS} s)"

# 5. Localhost traffic stays on loopback (the project's rule, as loopback_only checks for
# Iterum's own nodes): a lockstep run in a network namespace of its own that also has an
# "external" interface; not one packet may leave through it.
make_probe_namespace cyc || { echo "(loopback check skipped: needs root and iproute2 for a network namespace)"; exit 0; }
in_ns=(ip netns exec "$ns")
before="$(tx)"
run_with_drive in_namespace "$CFG" --
after="$(tx)"
completed in_namespace learned
cmp "$WORK/lockstep_a/trials.csv" "$WORK/in_namespace/trials.csv" || fail "in a namespace: trials.csv differs"
[ "$after" -eq "$before" ] || fail "$((after - before)) packets left through the external interface"
# Control: with Cyclone's own interface choice (an empty configuration) the drive alone
# does announce itself there: the probe sees a leak when there is one.
control_before="$(tx)"
CYCLONEDDS_URI='<CycloneDDS/>' ip netns exec "$ns" "$DRIVE" --domain "$ITERUM_DOMAIN" --join-timeout-s 2 \
  > "$WORK/control.drive.log" 2>&1 || true
control="$(($(tx) - control_before))"
[ "$control" -gt 0 ] || fail "control: Cyclone's default sent nothing on ext0: the probe cannot see a leak"
pass "loopback only: no packet on the external interface ($before -> $after), the same figures (control: $control packets)"
