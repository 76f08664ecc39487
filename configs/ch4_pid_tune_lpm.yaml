# Thesis chapter 4: PID auto-tuning through ILC on the linear piezoelectric motor (LPM).
# Phase 1 (4.1)-(4.3): PID1 plus a P-type ILC adjusting the reference, 20 cycles of the
# 0.25 Hz sinusoid with measurement noise. Phase 2 (4.4)-(4.12): after the last cycle, the
# least-squares PID2 from e and Delta-u (both filtered by H_f = 1600/(s^2+80s+1600)) and the
# final PID = PID1 + PID2 (4.13), written to pid_tuning.json.
# (Phase 3, the tuned PID alone, is not run by this config yet.)

experiment:
  name: ch4_pid_tune_lpm
  task: tune_pid
  trials: 20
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

learning:
  law: p_type_ilc            # (4.3) on the reference
  gain: 0.14                 # lambda
  shift_steps: 1

dds:
  domain_id: 0
