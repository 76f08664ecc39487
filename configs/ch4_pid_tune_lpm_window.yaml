# Thesis chapter 4 as ch4_pid_tune_lpm.yaml, with one change of ours (not the thesis'): the
# least-squares fit (4.11) over t in [0.1, 1.9] s only, which leaves the two velocity reversals
# (Coulomb friction jumps by 6 N there) out of it, so Kd2 comes out positive and the final PID
# is usable. Phase 3 then validates the tuned PID (not PID1 again), and its step figures are
# the ones REPRODUCTION.md's chapter 4 table quotes. The rest, as there, in one run. Phase 1 (4.1)-(4.3), trials 1-20: PID1 plus a P-type ILC adjusting the reference,
# the 0.25 Hz sinusoid, measurement noise. Phase 2 (4.4)-(4.12), after trial 20: the least-
# squares PID2 from e and Delta-u (filtered by H_f = 1600/(s^2+80s+1600)) and the final PID =
# PID1 + PID2 (4.13). Phase 3, trials 21-23: the final PID alone on the sinusoid, then PID1
# and the final PID on a step-setpoint sequence (Figure 4.10). pid_tuning.json has it all.

experiment:
  name: ch4_pid_tune_lpm_window
  task: tune_pid
  trials: 23                 # 20 ILC trials + 3 validation trials (tuning.ilc_trials + 3)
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
  fit_window_s: [0.1, 1.9]   # not the thesis': leaves the friction reversals out of (4.11)

learning:
  law: p_type_ilc            # (4.3) on the reference
  accept: asymptotic         # no Q-filter in the thesis: |1 - lambda G| just above 1 from 6780 rad/s (growth <= 1.01 over the run)
  gain: 0.14                 # lambda
  shift_steps: 1

dds:
  domain_id: 0

thesis:                      # what iterum reproduce and report.md compare
  chapter: 4
  section: "4.3"
  figures:
    - {label: "Kp2 (fit window)", source: "section 4.3", value: 0.7436, unit: V/µm,
       ours: "pid_tuning.json:/pid2/kp_V_per_um", tolerance: 0.01}
    - {label: "Kd2 (fit window)", source: "section 4.3", value: 0.0051, unit: V s/µm,
       ours: "pid_tuning.json:/pid2/kd_V_s_per_um",
       note: "positive now; rho Kd1 = 0.0033 is what the ILC's reference adjustment carries (notes)"}
    - {label: "tuned PID alone on the reference, e_RMS", source: "section 4.3", value: 0.81, unit: um,
       ours: "pid_tuning.json:/on_reference/tuned_e_rms_um"}
    - {label: "step rise time (10-90 %), tuned / PID1", source: "Figure 4.10", value: 1, check: below,
       ours: "pid_tuning.json:/steps/tuned/0/rise_time_s / pid_tuning.json:/steps/pid1/0/rise_time_s",
       note: "the thesis: shorter rise time; first step, 0 -> 10 mm"}
    - {label: "step settling time (2 %), tuned / PID1", source: "Figure 4.10", value: 1, check: below,
       ours: "pid_tuning.json:/steps/tuned/0/settling_time_s / pid_tuning.json:/steps/pid1/0/settling_time_s",
       note: "the thesis: shorter settling time"}
