#!/usr/bin/env bash
# iterum reproduce writes REPRODUCTION.md beside its results unless --write says where (the
# tracked file changes only on purpose), passes --domain to every run, and reports a
# one-sided claim as "within bound", not "reproduced"; iterum --version names the build.
source "$(dirname "$0")/lib.sh"
mkdir -p "$WORK/configs" "$WORK/cwd"
cp "$ITERUM_SOURCE_DIR/configs/ch5_rc_usual_delay.yaml" "$WORK/configs/"
cd "$WORK/cwd"
iterum reproduce --configs "$WORK/configs" --out "$WORK/out" --mode distributed --domain "$ITERUM_DOMAIN" > "$WORK/repro.log"
[ -f "$WORK/out/REPRODUCTION.md" ] || fail "no REPRODUCTION.md in the results root: $(cat "$WORK/repro.log")"
[ ! -e "$WORK/cwd/REPRODUCTION.md" ] || fail "REPRODUCTION.md written into the working directory"
grep -q '"mode": "distributed"' "$WORK/out/ch5_rc_usual_delay/summary.json" || fail "not run distributed"
grep -q "domain_id: $ITERUM_DOMAIN" "$WORK/out/ch5_rc_usual_delay/config.yaml" ||
  fail "the run did not get --domain $ITERUM_DOMAIN"
grep -q '| within bound |' "$WORK/out/REPRODUCTION.md" || fail "a one-sided check not reported as within bound"
grep -q '\[ch5_rc_usual_delay\](ch5_rc_usual_delay/report.md)' "$WORK/out/REPRODUCTION.md" ||
  grep -q '\[ch5_rc_usual_delay\](./ch5_rc_usual_delay/report.md)' "$WORK/out/REPRODUCTION.md" ||
  fail "links not relative to the file: $(grep -o 'Runs: .*' "$WORK/out/REPRODUCTION.md")"
iterum reproduce --configs "$WORK/configs" --out "$WORK/out2" --write "$WORK/elsewhere.md" > /dev/null
[ -f "$WORK/elsewhere.md" ] && [ ! -e "$WORK/out2/REPRODUCTION.md" ] || fail "--write not honoured"
pass "reproduce: results root by default, --write, --domain, within bound"

version="$(iterum --version)"
[[ "$version" =~ ^iterum\ [0-9]+\.[0-9]+\.[0-9]+\ \(git\ [0-9a-f]{7,}(-dirty)?\)$ ]] ||
  [[ "$version" =~ ^iterum\ [0-9]+\.[0-9]+\.[0-9]+\ \(git\ unknown ]] || fail "--version: '$version'"
pass "$version"
