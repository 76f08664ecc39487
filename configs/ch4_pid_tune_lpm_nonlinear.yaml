# Issue 20, item 5 (not the thesis'): chapter 4's auto-tuning as in ch4_pid_tune_lpm_window.yaml (the
# fit over [0.1, 1.9] s, so that both fits are usable: over the whole cycle, as the thesis fits, both
# the linear and the nonlinear Kd come out negative; EXAMPLES.md), with phase 2 fitting besides the linear PID a nonlinear
# equivalent of the ILC by the same least squares on the same trial 20: PID2[e] + f_c sign(v_d)
# + a_1 sin(2 pi x_d / tau) + b_1 cos(2 pi x_d / tau), tau the plant's ripple pitch (71.2 mm): the
# two nonlinear terms section 4.3 blames for the PID's compromise (learning/nonlinear_equivalent.hpp).
# Trials 21-23 as there; trial 24 runs the nonlinear equivalent alone on the sinusoid. pid_tuning.json's
# on_reference has the learner's trial 20, the linear PID alone and the nonlinear equivalent alone.

experiment:
  name: ch4_pid_tune_lpm_nonlinear
  task: tune_pid
  trials: 24                 # 20 ILC trials + 4 validation trials (tuning.ilc_trials + 4 with equivalent: both)
  timing: lockstep
  sample_time_s: 0.0001      # thesis silent; the thesis' final Kd = 0.0053 needs h < 0.25 ms with a
                             # backward-difference derivative, so 10 kHz (the experiment ran at 1 kHz)
  output_unit: um

plant:
  type: lpm                  # (4.14): 5.4 x'' = -35.1 x' + 8.1 u - f_fric - f_ripple
  mass_kg: 5.4
  damping_N_s_per_m: 35.1
  force_gain_N_per_V: 8.1
  travel_m: 0.2              # Table 4.1
  limits:                    # enforced by the plant, counted per trial
    end_stops_m: [-0.02, 0.22]  # Table 4.1's 200 mm travel, 20 mm margins (the moves use 0..0.085 m)
    # force_N: 40            # Table 4.1's peak force; not applied: the thesis' simulation shows no limit
  friction:                  # section 4.3, model (3.55)
    coulomb_N: 3
    viscous_N_s_per_m: 10
  ripple:                    # (4.15): 3 sin(2 pi x / 71200 um)
    amplitude_N: 3
    period_m: 0.0712
  substeps: 4
  measurement_noise:         # section 4.3: noise of unstated level; Table 4.1's 0.1 um resolution as sigma
    std_dev_m: 1.0e-7
    seed: 1
  reset_between_trials: true

controller:
  type: pid                  # PID1, section 4.3, per um of error
  kp_V_per_um: 0.045
  ki_V_per_um_s: 0.03
  kd_V_s_per_um: 0.0002

trajectory:
  type: sinusoid             # 0.25 Hz; from rest: A (1 - cos(2 pi 0.25 t))
  start_m: 0.0425            # offset = amplitude
  amplitude: 0.0425          # thesis silent; 42.5 mm gives its PID1-alone e_RMS of 12.9 um
  period_s: 4
  phase_rad: -1.5707963267948966

tuning:
  ilc_trials: 20             # section 4.3
  steps_m: [0.0, 0.010, 0.030, 0.015, 0.025, 0.0, 0.020, 0.005]   # thesis silent: set-points, m
  step_hold_s: 0.5           # each held 0.5 s: the 4 s trial
  fit_window_s: [0.1, 1.9]   # not the thesis': leaves the friction reversals out of (4.11); v_d > 0 throughout,
                             # so the Coulomb term is a constant offset here
  equivalent: both           # not the thesis': also the nonlinear equivalent, validated alone in trial 24
  ripple_harmonics: 1        # the LPM's ripple (4.15) is one harmonic

learning:
  law: p_type_ilc            # (4.3) on the reference
  accept: asymptotic         # no Q-filter in the thesis: |1 - lambda G| just above 1 from 6780 rad/s (growth <= 1.01 over the run)
  gain: 0.14                 # lambda
  shift_steps: 1

dds:
  domain_id: 0

