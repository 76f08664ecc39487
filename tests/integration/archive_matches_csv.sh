#!/usr/bin/env bash
# run.mat (supervisor/archive.hpp) is written by every run, in process and over DDS, by
# iterum tune and identify, by an interrupted run and a failed one (the launcher's verdict), and
# Debian's Python (h5py) reads in it every CSV's numbers, the config, the JSON files and the
# learning guard's events (archive_matches_csv.py). Domains: $ITERUM_DOMAIN and the next.
source "$(dirname "$0")/lib.sh"
PY="${ITERUM_PYTHON:-/usr/bin/python3}"  # Debian's, with python3-h5py (a pyenv python has none)
"$PY" -c 'import h5py' 2> /dev/null || fail "$PY has no h5py (Debian: apt-get install python3-h5py)"
check() { "$PY" "$ITERUM_SOURCE_DIR/tests/integration/archive_matches_csv.py" "$@" || fail "run.mat of $1"; }
cfgs="$ITERUM_SOURCE_DIR/configs"
# The default experiment, short: 2 trials of a 1 s move (2001 samples at 2 kHz).
short=(--set experiment.trials=2 --set trajectory.move_time_s=0.5)

iterum run "$cfgs/ch3_rbf_ilc_pmlm.yaml" --mode inprocess --out "$WORK/in" "${short[@]}" > "$WORK/in.log"
check "$WORK/in" 2
iterum run "$cfgs/ch3_rbf_ilc_pmlm.yaml" --out "$WORK/dist" "${short[@]}" --domain "$ITERUM_DOMAIN" > "$WORK/dist.log"
check "$WORK/dist" 2
grep -q '"mode": "distributed"' "$WORK/dist/summary.json" || fail "not a distributed run"

# The adaptive feedforward's estimates_NNN.csv; identify (ripple_spectrum.csv, identification.json).
iterum run "$cfgs/ch2_rls_pmlm.yaml" --mode inprocess --out "$WORK/rls" --set trajectory.move_time_s=0.5 > "$WORK/rls.log"
[ -f "$WORK/rls/estimates_001.csv" ] || fail "ch2_rls_pmlm wrote no estimates"
check "$WORK/rls" 1
iterum identify "$cfgs/ch2_identify_ripple.yaml" --mode inprocess --out "$WORK/identify" > "$WORK/identify.log"
check "$WORK/identify" 1
# tune: gains sent with the updates, pid_tuning.json (as distributed_matches_inprocess runs it).
iterum tune "$cfgs/ch4_pid_tune_lpm.yaml" --mode inprocess --out "$WORK/tune" --set experiment.trials=5 \
  --set tuning.ilc_trials=2 --set experiment.sample_time_s=0.0002 --set 'tuning.fit_window_s=[0.1, 1.9]' > "$WORK/tune.log"
[ -f "$WORK/tune/pid_tuning.json" ] || fail "tune wrote no pid_tuning.json"
check "$WORK/tune" 5

# Interrupted in process after its second trial: the archive holds the trials that finished.
"$ITERUM_BIN" run "$cfgs/ch3_ilc_pmlm.yaml" --mode inprocess --out "$WORK/int" > "$WORK/int.log" 2>&1 &
pid=$!
wait_trials "$WORK/int" 2
kill -INT "$pid"
set +e; wait "$pid"; rc=$?; set -e
[ $rc -eq 130 ] || fail "interrupted run: exit $rc"
grep -q '"status": "interrupted"' "$WORK/int/summary.json" || fail "not interrupted"
check "$WORK/int" "$(tail -n +2 "$WORK/int/trials.csv" | wc -l)"

# The plant killed mid-run: the supervisor archives what finished, then the launcher again
# with its verdict, which only it writes into summary.json.
domain=$((ITERUM_DOMAIN + 1))
"$ITERUM_BIN" run "$cfgs/ch3_ilc_pmlm.yaml" --out "$WORK/dead" --domain "$domain" > "$WORK/dead.log" 2>&1 &
pid=$!
wait_trials "$WORK/dead" 1
plant="$(own_pids plant "$domain")"
[ -n "$plant" ] || fail "plant node not found"
kill -KILL "$plant"
set +e; wait "$pid"; rc=$?; set -e
[ $rc -eq 1 ] || fail "exit $rc after the plant died: $(cat "$WORK/dead.log")"
check "$WORK/dead" "$(tail -n +2 "$WORK/dead/trials.csv" | wc -l)"
"$PY" - "$WORK/dead/run.mat" <<'EOF' || fail "run.mat of the failed run has not the launcher's verdict"
import json, sys, h5py
with h5py.File(sys.argv[1], "r") as f:
    status = json.loads(f["summary_json"][()].tobytes().decode("utf-16-le"))["status"]
    assert status == "failed: plant died (signal 9)", status
EOF
ls -a "$WORK"/* | grep -q '\.tmp' && fail "temporary file left behind"
pass "run.mat of every kind of run reads in Python as its CSVs say"
