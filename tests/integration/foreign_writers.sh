#!/usr/bin/env bash
# Foreign writers (SECURITY.md): an open domain trusts every participant, so every node
# checks whose writer each sample on the topics it reads comes from. A probe without
# credentials writes forged actuations (1e3 V, copying the step the plant waits for) on
# the run's domain:
# - dds.foreign_writers: warn (the default without security): the run completes, the
#   terminal warns as it happens, summary.json and the report name the probe's participant,
#   and the results are byte-identical to a clean run's (every forged actuation dropped);
# - dds.foreign_writers: fail: the run fails, its status naming the plant and the topic;
# - a clean run reports no foreign writer.
source "$(dirname "$0")/lib.sh"
probe="$(dirname "$ITERUM_BIN")/iterum_dds_probe"
[ -x "$probe" ] || fail "no $probe (build the iterum_dds_probe target)"
args=(--set experiment.trials=3 --set trajectory.move_time_s=1 --set trajectory.distance_m=0.05
  --set dds.trial_timeout_s=30 --domain "$ITERUM_DOMAIN")
FILES=(trials.csv trial_001.csv trial_002.csv trial_003.csv)
summary() {  # DIR PYTHON-EXPRESSION on j (summary.json)
  /usr/bin/python3 -c "import json, sys; j = json.load(open(sys.argv[1] + '/summary.json')); print($2)" "$1"
}

# --- a clean run: none ---------------------------------------------------------------------
iterum run "$CONFIG" --out "$WORK/clean" "${args[@]}" > "$WORK/clean.log" 2>&1 ||
  fail "the clean run failed: $(tail -5 "$WORK/clean.log")"
[ "$(summary "$WORK/clean" "j['foreign_writers']['count']")" = 0 ] ||
  fail "a clean run reports foreign writers: $(summary "$WORK/clean" "j['foreign_writers']")"
[ "$(summary "$WORK/clean" "j['foreign_writers']['policy']")" = warn ] || fail "the default policy is not warn"
grep -q "| foreign writers | none" "$WORK/clean/report.md" || fail "the clean run's report has no 'foreign writers: none'"
! grep -q "foreign writer" "$WORK/clean.log" || fail "a clean run warned of a foreign writer"
pass "a clean run: no foreign writer in summary.json, the report says none"

# run NAME [options]: a run with the forging probe beside it; the probe's words in NAME-probe.out
forged() {
  local name="$1" rc=0
  shift
  "$probe" --domain "$ITERUM_DOMAIN" --publish-actuations 120 > "$WORK/$name-probe.out" 2> "$WORK/$name-probe.err" &
  local p=$!
  sleep 1
  iterum run "$CONFIG" --out "$WORK/$name" "${args[@]}" "$@" > "$WORK/$name.log" 2>&1 || rc=$?
  kill -TERM $p 2> /dev/null || true
  wait $p 2> /dev/null || true
  grep -q "participant=" "$WORK/$name-probe.out" || fail "$name: the probe said nothing: $(cat "$WORK/$name-probe.err")"
  return $rc
}
probe_val() { grep -o "\b$2=[^ ]*" "$WORK/$1-probe.out" | head -1 | cut -d= -f2; }

# --- warn: completes, told, results unchanged ----------------------------------------------
forged warn || fail "warn: the run failed: $(tail -8 "$WORK/warn.log")"
[ "$(probe_val warn written)" -gt 0 ] || fail "warn: the probe wrote nothing: $(cat "$WORK/warn-probe.out")"
[ "$(probe_val warn matched_readers)" -ge 1 ] || fail "warn: the forged actuations matched no reader (the plant's)"
guid="$(probe_val warn participant)"
for f in "${FILES[@]}"; do
  cmp "$WORK/clean/$f" "$WORK/warn/$f" || fail "warn: $f differs from the clean run: a forged actuation was applied"
done
[ "$(summary "$WORK/warn" "j['status']")" = complete ] || fail "warn: status $(summary "$WORK/warn" "j['status']")"
got="$(summary "$WORK/warn" "' '.join(w['node'] + ':' + w['topic'] + ':' + w['writer'] + ':' + str(w['samples_dropped'] > 0) for w in j['foreign_writers']['writers'])")"
[ "$got" = "plant:iterum/actuation:$guid:True" ] || fail "warn: summary.json's foreign_writers are '$got', expected the probe ($guid) seen by the plant"
grep -q "warning: the plant saw a foreign writer on iterum/actuation: participant $guid" "$WORK/warn.log" ||
  fail "warn: no warning on the terminal: $(head -5 "$WORK/warn.log")"
grep -q "| foreign writers | the plant saw participant $guid on iterum/actuation" "$WORK/warn/report.md" ||
  fail "warn: the report does not name the foreign writer: $(grep -i foreign "$WORK/warn/report.md")"
[ "$(summary "$WORK/warn" "'plant' in j['dropped_samples']['above_threshold']")" = True ] ||
  fail "warn: the plant's drops are not above the threshold in summary.json"
pass "warn: the run completed bit-identical to the clean one; terminal, summary.json and report name $guid on iterum/actuation"

# --- fail: the run fails, naming the node and the topic ------------------------------------
if forged fail --set dds.foreign_writers=fail; then fail "fail: the run completed despite the foreign writer"; fi
status="$(summary "$WORK/fail" "j['status']")"
case "$status" in
  failed:*plant*"foreign writer on iterum/actuation"*"$guid"* | failed:*plant*"foreign writer on iterum/actuation"*) ;;
  *) fail "fail: the status does not name the plant and iterum/actuation: '$status'" ;;
esac
grep -q "iterum: failed: plant" "$WORK/fail.log" || fail "fail: the launcher's verdict does not blame the plant: $(tail -3 "$WORK/fail.log")"
pass "fail: the run failed: $status"
