#!/usr/bin/env bash
# One log format for every process (core/log): each line of each node's log, and each line
# the launcher writes on stderr, is "<date> <time>.<microseconds> [role@host] level: text"
# naming the process' own role; --log-level is passed on to the nodes; --verbose shows
# debug lines; a bad level is refused.
source "$(dirname "$0")/lib.sh"
args=(--domain "$ITERUM_DOMAIN" --set experiment.trials=2)
host="$(hostname)"

# Every line of $1 is a log line of role $2 on this host; $1 has at least one line.
all_of_role() {
  [ -s "$1" ] || fail "$1 is empty"
  local bad
  bad="$(not_log_lines "$1")"
  [ -z "$bad" ] || fail "$1: lines not in the log's format: $bad"
  bad="$(grep -v "\[$2@$host] " "$1" || true)"
  [ -z "$bad" ] || fail "$1: lines not of the $2 on $host: $bad"
}

# 1. The default level (info): each node's log is its own lines, in the format; no debug.
iterum run "$CONFIG" --out "$WORK/info" "${args[@]}" > "$WORK/info.out" 2> "$WORK/info.err" ||
  fail "run: $(cat "$WORK/info.out" "$WORK/info.err")"
for role in plant controller supervisor; do
  all_of_role "$WORK/info/logs/$role.log" "$role"
  ! grep -q "] debug: " "$WORK/info/logs/$role.log" || fail "$role.log has debug lines at the default level"
done
grep -q "$(said plant)joined run [0-9]* on DDS domain $ITERUM_DOMAIN$" "$WORK/info/logs/plant.log" || fail "plant: no joined line"
grep -q "$(said supervisor)trial   2/2  e_max = " "$WORK/info/logs/supervisor.log" || fail "supervisor: no per-trial line"
[ -z "$(not_log_lines "$WORK/info.err")" ] || fail "launcher stderr: $(not_log_lines "$WORK/info.err")"
grep -q "^iterum: done; results in $WORK/info" "$WORK/info.out" || fail "the run's output changed: $(cat "$WORK/info.out")"
pass "info: every line in the format, role and host named: $(head -1 "$WORK/info/logs/plant.log")"

# 2. --log-level warn reaches the nodes: no info line in any log.
iterum run "$CONFIG" --out "$WORK/warn" "${args[@]}" --log-level warn > "$WORK/warn.out" 2>&1 ||
  fail "run --log-level warn: $(cat "$WORK/warn.out")"
for role in plant controller supervisor; do
  ! grep -q "] info: " "$WORK/warn/logs/$role.log" || fail "--log-level warn: $role.log: $(cat "$WORK/warn/logs/$role.log")"
  [ -z "$(not_log_lines "$WORK/warn/logs/$role.log")" ] || fail "$role.log: $(not_log_lines "$WORK/warn/logs/$role.log")"
done
[ "$(tail -n +2 "$WORK/warn/trials.csv" | wc -l)" -eq 2 ] || fail "--log-level warn: the run did not complete"
pass "--log-level warn: no info line in any node's log"

# 3. --verbose: every node on the terminal, its debug lines too, each line in the format.
iterum run "$CONFIG" --out "$WORK/verbose" "${args[@]}" --verbose > "$WORK/verbose.out" 2> "$WORK/verbose.err" ||
  fail "run --verbose: $(cat "$WORK/verbose.out" "$WORK/verbose.err")"
[ -z "$(not_log_lines "$WORK/verbose.err")" ] || fail "--verbose stderr: $(not_log_lines "$WORK/verbose.err")"
for role in launcher plant controller supervisor; do
  grep -q "^.* \[$role@$host] debug: " "$WORK/verbose.err" || fail "--verbose: no debug line of the $role: $(cat "$WORK/verbose.err")"
done
grep -q "$(said launcher)starting .* node plant .*--log-level debug" "$WORK/verbose.err" || fail "the level is not passed to the nodes"
pass "--verbose: debug lines of the launcher and every node, each line in the format"

# 4. In process: its log file in the format, as the role iterum.
iterum run "$CONFIG" --mode inprocess --out "$WORK/inprocess" --set experiment.trials=2 > "$WORK/inprocess.out" 2>&1 ||
  fail "inprocess: $(cat "$WORK/inprocess.out")"
all_of_role "$WORK/inprocess/logs/inprocess.log" iterum
pass "inprocess: $(head -1 "$WORK/inprocess/logs/inprocess.log")"

# 5. A bad level is refused before anything runs: exit status 2, the levels named.
set +e
iterum run "$CONFIG" --out "$WORK/bad" "${args[@]}" --log-level loud > "$WORK/bad.err" 2>&1; rc=$?
iterum node plant --config "$CONFIG" --log-level WARN > "$WORK/bad-node.err" 2>&1; nrc=$?
set -e
[ $rc -eq 2 ] && [ ! -e "$WORK/bad" ] || fail "--log-level loud: exit $rc: $(cat "$WORK/bad.err")"
grep -q 'unknown log level "loud" (one of trace, debug, info, warn, error, off)' "$WORK/bad.err" || fail "$(cat "$WORK/bad.err")"
[ $nrc -eq 2 ] && grep -q 'unknown log level "WARN"' "$WORK/bad-node.err" || fail "node --log-level WARN: exit $nrc"
pass "a bad level is refused: $(grep -o 'unknown log level.*' "$WORK/bad.err")"
