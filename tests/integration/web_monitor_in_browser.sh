#!/usr/bin/env bash
# iterum monitor --web in a real browser: headless Chromium opens the live page while a
# distributed run goes on, and the page shows every trial of it as it happens: the e_MAX /
# e_RMS chart reaches all the run's trials (values from trials.csv), the e(t) chart the last
# trial's record, and the node table the three nodes. Skipped (77) without chromium.
source "$(dirname "$0")/lib.sh"
command -v chromium > /dev/null 2>&1 || { echo "SKIP: chromium is not installed"; exit 77; }
command -v python3 > /dev/null 2>&1 || { echo "SKIP: python3 is not installed"; exit 77; }
trials=10
# The learner waits 0.5 s per update (lockstep: same results), so the run outlasts the
# browser's start on a fast machine too and the page has trials still to come.
args=(--set experiment.trials=$trials --set trajectory.move_time_s=1 --set supervisor.artificial_delay_s=0.5
      --domain "$ITERUM_DOMAIN")

# The monitor first (port 0: a free one, printed), so it sees the run from its first trial;
# the binary itself in the background (not the iterum function's subshell), to signal it.
"$ITERUM_BIN" monitor --web --port 0 --config "$CONFIG" "${args[@]}" > "$WORK/monitor.log" 2>&1 & monitor=$!
cleanup_hooks+=("kill $monitor 2>/dev/null")
url=""
for _ in $(seq 200); do
  url="$(grep -Eo 'http://127\.0\.0\.1:[0-9]+/' "$WORK/monitor.log" || true)"
  [ -n "$url" ] && break
  kill -0 $monitor 2>/dev/null || fail "the monitor ended: $(cat "$WORK/monitor.log")"
  sleep 0.05
done
[ -n "$url" ] || fail "the monitor printed no URL: $(cat "$WORK/monitor.log")"
# --bind is explicit: by default nothing listens beyond this machine.
port="${url##*:}" port="${port%/}"
listening="$(ss -Htln "sport = :$port")"
grep -q "127.0.0.1:$port" <<< "$listening" && [ "$(wc -l <<< "$listening")" -eq 1 ] ||
  fail "the monitor does not listen on 127.0.0.1 only: $listening"

iterum run "$CONFIG" --out "$WORK/run" "${args[@]}" > "$WORK/run.log" 2>&1 & run=$!
cleanup_hooks+=("kill $run 2>/dev/null")
# The browser opens the page once the first trial is done, while the others run.
for _ in $(seq 1200); do
  [ -f "$WORK/run/trials.csv" ] && [ "$(tail -n +2 "$WORK/run/trials.csv" | wc -l)" -ge 1 ] && break
  kill -0 $run 2>/dev/null || fail "run ended early: $(tail -5 "$WORK/run.log")"
  sleep 0.05
done
done_when_opened="$(tail -n +2 "$WORK/run/trials.csv" | wc -l)"
timeout 300 python3 "$ITERUM_SOURCE_DIR/tests/tools/browser_check.py" "$url" --trials $trials --timeout 240 \
  --screenshot "$WORK/page.png" --dom "$WORK/page.html" > "$WORK/browser.txt" 2>&1 ||
  fail "the page did not show the $trials trials: $(cat "$WORK/browser.txt")"
wait $run || fail "run failed: $(tail -5 "$WORK/run.log")"
cat "$WORK/browser.txt"
[ "$done_when_opened" -lt $trials ] || fail "the run was over before the browser opened the page"
fact() { sed -n "s/^$1=//p" "$WORK/browser.txt"; }

# Live: the page saw the trials chart grow while it was open, not only the end state.
grep -Eq "^seen trials=[1-9]" "$WORK/browser.txt" || fail "no trial on the chart"
first_seen="$(grep -Eo '^seen trials=[1-9][0-9]*' "$WORK/browser.txt" | head -1 | cut -d= -f2)"
[ "$first_seen" -lt $trials ] || fail "the page showed all trials at once: not live"
[ "$(fact trials)" -eq $trials ] || fail "the trials chart has $(fact trials) trials, expected $trials"
[ "$(fact trials_canvas)" = True ] && [ "$(fact error_canvas)" = True ] || fail "uPlot drew no chart"
[ "$(fact error_trial)" -eq $trials ] || fail "e(t) is of trial $(fact error_trial), expected $trials"
# 4001 samples (2 s at 2 kHz), drawn decimated to at most 4000 points.
points="$(fact points)"
[ "$points" -gt 2000 ] && [ "$points" -le 4000 ] || fail "e(t) has $points points"
for role in plant controller supervisor; do
  grep -Eq "^rows=.*\b$role:(running|done)\b" "$WORK/browser.txt" || fail "no $role row"
done
grep -q 'id="trials-chart" data-trials="'$trials'"' "$WORK/page.html" || fail "the DOM dump has no data-trials=$trials"
[ "$(stat -c %s "$WORK/page.png")" -gt 20000 ] || fail "the screenshot is (nearly) empty"

# The chart's figures are the run's: its last e_MAX is trials.csv's (as the status rounds it, 4 decimals).
csv_e_max="$(tail -1 "$WORK/run/trials.csv" | cut -d, -f2)"
awk -v a="$(fact last_e_max)" -v b="$csv_e_max" 'BEGIN { d = a - b; exit !(d < 6e-5 && d > -6e-5) }' ||
  fail "the chart's last e_MAX is $(fact last_e_max), trials.csv's $csv_e_max"
[ -n "${ITERUM_WEB_SCREENSHOT:-}" ] && cp "$WORK/page.png" "$ITERUM_WEB_SCREENSHOT"

# Ctrl-C (SIGINT) ends the monitor promptly, its event streams and all.
kill -INT $monitor
for _ in $(seq 100); do kill -0 $monitor 2>/dev/null || break; sleep 0.05; done
! kill -0 $monitor 2>/dev/null || fail "the monitor outlived SIGINT by 5 s"
wait $monitor || fail "the monitor exited with $?"
pass "the browser showed the run's $trials trials live (first seen: $first_seen)"
