#!/usr/bin/env bash
# The project's correctness oracle: lockstep over DDS (three processes) is bit-identical
# to the in-process run, per-trial figures and per-sample CSVs alike: for learning in the
# supervisor (ILC), in the controller (online RBF, RLS with a noisy plant), and both; and
# the laws beyond the thesis (filtered ILC with its Q-filter, gradient ILC, norm-optimal ILC,
# model-free ILC with its probe rollouts); chapter 4's tuner with the nonlinear equivalent's
# fourth validation trial, and with chapter 5's RC as its learner; and two axes in one plant
# and one controller node (xy_lti_ilc: one value per axis in every sample; the H-gantry with
# cross-coupled ILC: two coupled axes in one plant node).
source "$(dirname "$0")/lib.sh"
# summary.json but for what differs by nature: the mode, the wall time, the config's path,
# and the DDS domain's figures (foreign writers, dropped samples), which only a distributed run has.
strip() {
  /usr/bin/python3 -c 'import json, sys
j = json.load(open(sys.argv[1]))
for k in ("mode", "wall_time_s", "config_file", "foreign_writers", "dropped_samples"): j.pop(k, None)
print(json.dumps(j, indent=2))' "$1"
}
for name in ch3_ilc_pmlm ch3_rbf_ilc_pmlm ch2_rls_pmlm_robust ch5_rc_delay_robust ch6_pilc_disturbance ch4_pid_tune_lpm \
  ch3_filtered_ilc_pmlm ch6_gradient_ilc_none ch6_norm_optimal_ilc_none ch3_model_free_ilc_pmlm \
  ch4_pid_tune_lpm_nonlinear ch5_rc_delay_pid_tune xy_lti_ilc gantry_cross_coupled_ilc; do
  cfg="$ITERUM_SOURCE_DIR/configs/$name.yaml"
  args=(--set experiment.trials=3 --domain "$ITERUM_DOMAIN")
  more=()
  # model-free ILC: one iteration (a learning trial, two probes), then the learned update's trial
  [ "$name" = ch3_model_free_ilc_pmlm ] && args=(--set experiment.trials=4 --domain "$ITERUM_DOMAIN") && more=(trial_004.csv)
  # chapter 4: gains and a reference sent with the updates (2 ILC trials, then 3 validation)
  [ "$name" = ch4_pid_tune_lpm ] && args=(--set experiment.trials=5 --set tuning.ilc_trials=2
    --set experiment.sample_time_s=0.0002 --set 'tuning.fit_window_s=[0.1, 1.9]' --domain "$ITERUM_DOMAIN")
  # the nonlinear equivalent: 2 ILC trials, 3 validation trials, then the equivalent alone (its
  # gains and its feedforward sent with the update)
  [ "$name" = ch4_pid_tune_lpm_nonlinear ] && args=(--set experiment.trials=6 --set tuning.ilc_trials=2
    --set experiment.sample_time_s=0.0002 --domain "$ITERUM_DOMAIN") && more=(trial_004.csv trial_005.csv trial_006.csv)
  # chapter 5's RC as the tuner's learner: 2 cycles, then the 3 validation trials
  [ "$name" = ch5_rc_delay_pid_tune ] && args=(--set experiment.trials=5 --set tuning.ilc_trials=2
    --domain "$ITERUM_DOMAIN") && more=(trial_004.csv trial_005.csv)
  iterum run "$cfg" --mode inprocess --out "$WORK/$name-in" "${args[@]}" > "$WORK/$name-in.log"
  iterum run "$cfg" --out "$WORK/$name-dist" "${args[@]}" > "$WORK/$name-dist.log"
  for f in trials.csv trial_001.csv trial_002.csv trial_003.csv "${more[@]}" config.yaml $(cd "$WORK/$name-in" && ls pid_tuning.json 2>/dev/null); do
    cmp "$WORK/$name-in/$f" "$WORK/$name-dist/$f" || fail "$name: $f differs between inprocess and distributed"
  done
  # summary.json: identical but for the mode and the wall time
  diff <(strip "$WORK/$name-in/summary.json") <(strip "$WORK/$name-dist/summary.json") || fail "$name: summary.json differs"
  grep -q '"mode": "distributed"' "$WORK/$name-dist/summary.json" || fail "distributed summary does not say so"
  /usr/bin/python3 -c 'import json, sys; sys.exit(json.load(open(sys.argv[1]))["foreign_writers"]["count"] != 0)' \
    "$WORK/$name-dist/summary.json" || fail "$name: the distributed run reports foreign writers"
  [ "$(tail -n +2 "$WORK/$name-in/trials.csv" | wc -l)" -ge 3 ] || fail "expected every trial"
  [ "$(wc -l < "$WORK/$name-dist/trial_001.csv")" -gt 200 ] || fail "expected the whole trial per sample"
  if [ -f "$WORK/$name-in/estimates_001.csv" ]; then
    cmp "$WORK/$name-in/estimates_003.csv" "$WORK/$name-dist/estimates_003.csv" || fail "$name: estimates differ"
  fi
  if [ "$name" = ch4_pid_tune_lpm_nonlinear ]; then  # the equivalent's line reaches the console, both ways
    for run in in dist; do
      grep -q 'PID tuner, nonlinear equivalent (.*): alone on x_d e_rms' "$WORK/$name-$run.log" ||
        fail "$name ($run): no nonlinear equivalent line"
    done
  fi
  if [ "$name" = ch4_pid_tune_lpm ]; then  # the tuner's gains and verdict reach the console, both ways
    for run in in dist; do
      grep -q 'PID tuner, phase 2: PID2 = .*final PID = .*: usable' "$WORK/$name-$run.log" || fail "$name ($run): no PID2/final PID line"
      grep -q 'PID tuner, phase 3 (PID1 -> the final PID)' "$WORK/$name-$run.log" || fail "$name ($run): no phase 3 line"
    done
  fi
  pass "$name: distributed == inprocess, bit for bit ($(tail -1 "$WORK/$name-dist/trials.csv"))"
done
