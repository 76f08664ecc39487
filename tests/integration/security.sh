#!/usr/bin/env bash
# DDS Security (SECURITY.md), with the demo PKI of scripts/make-demo-pki:
# (a) a secured lockstep run gives byte-identical results to an unsecured one;
# (b) during secured runs, a participant without credentials (or one whose certificate
#     comes from another CA) receives nothing, and its forged actuations reach no reader;
# (c) an authenticated identity without the right to publish actuations (intruder) gets
#     no actuation writer, or one no reader matches;
# and the results stay identical throughout. Controls keep it from passing vacuously: the
# same probe without credentials does receive (and reach the plant) in an unsecured run,
# and authenticated probes (monitor, intruder) do receive during the secured ones.
source "$(dirname "$0")/lib.sh"
PROBE="$(dirname "$ITERUM_BIN")/iterum_dds_probe"
[ -x "$PROBE" ] || fail "no probe at $PROBE (build the iterum_dds_probe target)"
command -v openssl > /dev/null || fail "openssl is missing (scripts/lib.sh lists it)"

PKI="$WORK/pki"
MAKE_PKI="$ITERUM_SOURCE_DIR/scripts/make-demo-pki"
"$MAKE_PKI" "$PKI" > "$WORK/pki.log" || fail "make-demo-pki failed"
# Idempotent: a second run regenerates everything (a new CA) and leaves other files alone.
cp "$PKI/ca.pem" "$WORK/first-ca.pem"
touch "$PKI/unrelated"
"$MAKE_PKI" "$PKI" > "$WORK/pki.log" || fail "make-demo-pki failed on an existing directory"
! cmp -s "$PKI/ca.pem" "$WORK/first-ca.pem" || fail "make-demo-pki did not regenerate the CA"
[ -f "$PKI/unrelated" ] || fail "make-demo-pki removed a file it did not make"
for role in plant controller supervisor monitor intruder; do
  for f in cert.pem key.pem permissions.p7s; do [ -s "$PKI/$role/$f" ] || fail "make-demo-pki made no $role/$f"; done
  openssl verify -CAfile "$PKI/ca.pem" "$PKI/$role/cert.pem" > /dev/null || fail "$role/cert.pem is not signed by ca.pem"
done
[ -s "$PKI/governance.p7s" ] || fail "make-demo-pki made no governance.p7s"
"$MAKE_PKI" "$WORK/foreign-pki" > /dev/null || fail "make-demo-pki failed"  # another CA, same names
# A missing file is named when the participant is created.
cp -r "$PKI" "$WORK/broken-pki" && rm "$WORK/broken-pki/monitor/key.pem"
rc=0
"$PROBE" --domain "$ITERUM_DOMAIN" --listen 1 --pki-dir "$WORK/broken-pki" --role monitor > /dev/null 2> "$WORK/broken.err" || rc=$?
if [ "$rc" -eq 0 ] || ! grep -q "missing .*monitor/key.pem" "$WORK/broken.err"; then
  fail "a missing key was not reported: rc $rc, $(cat "$WORK/broken.err")"
fi

# Short lockstep runs: 3 trials of 3001 samples.
# A lost peer fails a run in 120 s, not the default 300 (dds: is not part of the results).
# 30 s was too short beside a parallel build (load 23): the secured nodes' handshakes had
# not matched after 30 s ("DDS discovery did not match the plant and the supervisor"),
# where a secured run takes 25 s in all at load 12. Likewise the stall timeout (the first
# measurement's wait too): 30 s, not 10: at load 15-20 a plant whose secured handshakes with
# the listening probes were still under way sent its first measurement after more than 10 s.
ARGS=(--set experiment.trials=3 --set experiment.sample_time_s=0.002 --set dds.trial_timeout_s=120
  --set dds.stall_timeout_s=30 --domain "$ITERUM_DOMAIN")
SECURE=(--set dds.security.enabled=true --set "dds.security.pki_dir=$PKI")
FILES=(trials.csv trial_001.csv trial_002.csv trial_003.csv)

now() { date +%s.%N; }
# experiment NAME [iterum run options]: runs it, prints and records its wall time.
declare -A WALL
# A secured run beside a participant that fails authentication (the probes below) sometimes
# never gets its own nodes matched with Fast DDS 2.9: the join or the first sample times out
# although no sample of the attacker got in (seen in 2 of 4 runs on a quiet machine after the nodes gained
# the foreign-writer and run-event endpoints; SECURITY.md, "Known limits"). Such a run, and
# only such a run (nothing received from the run yet), is tried once more and counted.
JOIN_FAILED='no run start from the supervisor within|no measurement from the plant \(trial 1, step 0\)|no ready controller within|DDS discovery did not match'
RETRIES=0
experiment() {
  local name="$1" t0 t1
  shift
  t0="$(now)"
  if ! iterum run "$CONFIG" --out "$WORK/$name" "${ARGS[@]}" "$@" > "$WORK/$name.log" 2>&1; then
    grep -Eq "$JOIN_FAILED" "$WORK/$name.log" && [ ! -s "$WORK/$name/trials.csv" ] ||
      { tail -20 "$WORK/$name.log" >&2; fail "the $name run failed"; }
    RETRIES=$((RETRIES + 1))
    echo "RETRY: the $name run's nodes did not match: $(grep -Em1 "$JOIN_FAILED" "$WORK/$name.log" | cut -c1-160)"
    mv "$WORK/$name.log" "$WORK/$name.first.log"
    rm -rf "$WORK/$name"
    t0="$(now)"
    iterum run "$CONFIG" --out "$WORK/$name" "${ARGS[@]}" "$@" > "$WORK/$name.log" 2>&1 ||
      { tail -20 "$WORK/$name.log" >&2; fail "the $name run failed (twice)"; }
  fi
  t1="$(now)"
  WALL[$name]="$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')"
  [ "$(tail -n +2 "$WORK/$name/trials.csv" | wc -l)" -eq 3 ] || fail "the $name run did not record 3 trials"
  [ "$(wc -l < "$WORK/$name/trial_003.csv")" -gt 3000 ] || fail "the $name run has no per-sample CSV"
  echo "$name: ${WALL[$name]} s wall time"
}
same_results() {  # NAME: identical to the unsecured reference run
  local f
  for f in "${FILES[@]}"; do
    cmp "$WORK/plain/$f" "$WORK/$1/$f" || fail "$1: $f differs from the unsecured run"
  done
}

# Probes run in the background for the whole experiment, stopped (SIGTERM: they print
# what they saw) when it is over.
probe_pids=()
probe_names=()
probe() {  # NAME probe-arguments...
  local name="$1"
  shift
  "$PROBE" --domain "$ITERUM_DOMAIN" "$@" > "$WORK/$name.out" 2> "$WORK/$name.err" &
  probe_pids+=("$!")
  probe_names+=("$name")
}
stop_probes() {
  local i rc
  for i in "${!probe_pids[@]}"; do kill -TERM "${probe_pids[$i]}" 2> /dev/null || true; done
  for i in "${!probe_pids[@]}"; do
    rc=0
    wait "${probe_pids[$i]}" || rc=$?
    [ "$rc" -eq 0 ] || { cat "$WORK/${probe_names[$i]}.err" >&2; fail "probe ${probe_names[$i]} exited with $rc"; }
    echo "  probe ${probe_names[$i]}: $(cat "$WORK/${probe_names[$i]}.out")"
  done
  probe_pids=()
  probe_names=()
}
val() {  # PROBE KEY: the number it reported
  local v
  v="$(grep -o "\b$2=[^ ]*" "$WORK/$1.out" | head -1 | cut -d= -f2)"
  [ -n "$v" ] || fail "probe $1 reported no $2: $(cat "$WORK/$1.out" "$WORK/$1.err")"
  echo "$v"
}

# --- (a) secured == unsecured, byte for byte; wall times of the two clean runs -----------
experiment plain
experiment secure "${SECURE[@]}"
grep -A1 "security:" "$WORK/secure/config.yaml" | grep -q "enabled: true" ||
  fail "the secured run's config.yaml does not show security enabled"
same_results secure
pass "(a) secured run == unsecured run, byte for byte (${FILES[*]})"

# --- control: in an unsecured run the same probes do see and reach the nodes -------------
probe ctl-listen --listen 400
probe ctl-publish --publish-actuations 400
sleep 1
# (may fail: 1e3 V inputs are not a plant's friend; what counts here is the probes' view)
iterum run "$CONFIG" --out "$WORK/plain-attacked" "${ARGS[@]}" > "$WORK/plain-attacked.log" 2>&1 ||
  echo "control: the unsecured run under forged actuations failed: $(tail -1 "$WORK/plain-attacked.log")"
stop_probes
[ "$(val ctl-listen measurements)" -gt 0 ] || fail "control: an unsecured probe received no measurements (probe broken?)"
genuine=$(($(val ctl-listen actuations) - $(val ctl-listen forged_actuations)))
[ "$genuine" -gt 0 ] || fail "control: an unsecured probe received none of the controller's actuations"
[ "$(val ctl-listen forged_actuations)" -gt 0 ] || fail "control: the forged actuations reached no probe"
# its readers: the plant's and the listening probe's
[ "$(val ctl-publish matched_readers)" -ge 2 ] || fail "control: forged actuations did not match the plant's reader"
[ "$(val ctl-publish measurements_seen)" -gt 0 ] || fail "control: the publishing probe saw no measurement"
if [ -f "$WORK/plain-attacked/trials.csv" ] && cmp -s "$WORK/plain/trials.csv" "$WORK/plain-attacked/trials.csv"; then
  echo "control: forged actuations left the unsecured results unchanged (the plant drops a foreign writer's)"
else
  echo "control: forged actuations changed the unsecured results, as expected without security"
fi
pass "control: without security the probe receives everything and its actuations reach the plant"

# --- (b) no credentials: nothing in. Control: the monitor identity does receive. ---------
# (At most two probes per secured run: with four at once, some failing authentication,
# Fast DDS 2.9 sometimes failed to match or repair the nodes' own traffic: SECURITY.md.
# The probed runs are --verbose, so the launcher adds no participant of its own that
# follows the run: with it, a loaded machine once saw the monitor probe never match the
# controller's actuation writer (1 run in 4). The secured run of (a) keeps the follower.)
# The same known problem can hit the control instead: the monitor probe once matched the
# controller's writer but never the plant's (measurements=0 actuations=9003), the
# unauthenticated probe beside it. Then, and only then, (b) is tried once more and counted;
# whatever the unauthenticated probe received fails the test at once.
listened() {
  probe unauth-listen --listen 400
  probe monitor-listen --listen 400 --pki-dir "$PKI" --role monitor
  sleep 1
  experiment secure-listened "${SECURE[@]}" --verbose
  stop_probes
  [ "$(val unauth-listen measurements)" -eq 0 ] || fail "(b) an unauthenticated probe received measurements"
  [ "$(val unauth-listen actuations)" -eq 0 ] || fail "(b) an unauthenticated probe received actuations"
  [ "$(val unauth-listen matched_writers)" -eq 0 ] || fail "(b) an unauthenticated probe matched a writer"
  [ "$(val monitor-listen measurements)" -gt 0 ] && [ "$(val monitor-listen actuations)" -gt 0 ]
}
if ! listened; then
  RETRIES=$((RETRIES + 1))
  echo "RETRY: the monitor identity did not match every node: $(cat "$WORK/monitor-listen.out")"
  rm -rf "$WORK/secure-listened"
  listened || fail "(b) control: the monitor identity received no measurements or no actuations (twice): $(cat "$WORK/monitor-listen.out")"
fi
[ "$(val monitor-listen forged_actuations)" -eq 0 ] || fail "(b) the monitor saw forged actuations"
same_results secure-listened
pass "(b) without credentials: 0 measurements, 0 actuations, 0 writers matched; results identical"

# --- (b) another CA's certificate: nothing in; (c) the intruder cannot actuate ------------
probe foreign-listen --listen 400 --pki-dir "$WORK/foreign-pki" --role monitor
probe intruder-publish --publish-actuations 400 --pki-dir "$PKI" --role intruder
sleep 1
experiment secure-intruded "${SECURE[@]}" --verbose
stop_probes
[ "$(val foreign-listen measurements)" -eq 0 ] || fail "(b) a certificate of another CA received measurements"
[ "$(val foreign-listen actuations)" -eq 0 ] || fail "(b) a certificate of another CA received actuations"
[ "$(val foreign-listen matched_writers)" -eq 0 ] || fail "(b) a certificate of another CA matched a writer"
[ "$(val intruder-publish measurements_seen)" -gt 0 ] ||
  fail "(c) control: the intruder (authenticated, may read) saw no measurement: did it take part?"
if [ "$(val intruder-publish actuation_writer)" = created ]; then
  [ "$(val intruder-publish matched_readers)" -eq 0 ] || fail "(c) the intruder's actuation writer matched a reader"
  echo "(c) the intruder got an actuation writer locally, but no reader matched it"
else
  grep -q "writer on iterum/actuation refused" "$WORK/intruder-publish.err" || fail "(c) writer denied for an unknown reason"
  echo "(c) access control refused the intruder an actuation writer"
fi
same_results secure-intruded
pass "(b) with another CA's certificate: 0 measurements, 0 actuations, 0 writers matched"
pass "(c) an authenticated identity without actuation rights cannot actuate; results identical"

# --- (b) forged actuations without credentials reach no reader ---------------------------
probe unauth-publish --publish-actuations 400
sleep 1
experiment secure-forged "${SECURE[@]}" --verbose
stop_probes
[ "$(val unauth-publish matched_readers)" -eq 0 ] || fail "(b) unauthenticated actuations matched a reader"
[ "$(val unauth-publish written)" -gt 0 ] || fail "(b) the unauthenticated probe did not even try to write"
[ "$(val unauth-publish measurements_seen)" -eq 0 ] || fail "(b) the unauthenticated probe saw measurements"
same_results secure-forged
pass "(b) forged actuations without credentials: 0 readers matched; results identical"

plain="${WALL[plain]}" secure="${WALL[secure]}"
echo "cost: unsecured $plain s, secured $secure s, ratio $(awk -v a="$plain" -v b="$secure" 'BEGIN { printf "%.2f", b / a }')"
pass "DDS Security: authenticated, access-controlled, encrypted, and bit-identical ($RETRIES run(s) retried after DDS Security handshakes did not complete)"
