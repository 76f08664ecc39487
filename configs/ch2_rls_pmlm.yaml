# Thesis section 2.5: adaptive feedforward compensation of force ripple. PID feedback plus
# the feedforward of (2.18) from online RLS estimates (2.21)-(2.28) of a, b, A1, A2, on the
# reduced model (2.10)/(2.15). Compare with configs/ch2_pid_pmlm.yaml (PID alone).

experiment:
  name: ch2_rls_pmlm
  trials: 1                  # one 0 -> 0.3 m move, as in Figures 2.9-2.11
  timing: lockstep
  sample_time_s: 0.0004      # thesis silent for the simulation; 2.5 kHz as in its experiment (2.6)
  output_unit: um

plant:
  type: pmlm                 # section 2.5: K_f 130, K_e 123, R 16.8, M 5.4 -> a = 176.2566, b = 1.433
  force_constant_N_per_A: 130
  resistance_ohm: 16.8
  back_emf_V_s_per_m: 123
  mass_kg: 5.4
  inductance_H: 0.0174
  electrical_dynamics: false # the reduced model (2.10) itself
  travel_m: 2.054
  limits:                    # enforced by the plant, counted per trial (LD3810 data sheet)
    input_max: 320           # V, continuous working voltage
    force_N: 1300            # peak force
    end_stops_m: [-0.1, 1.954]  # 2054 mm of travel; the moves start 100 mm from the lower stop
  ripple:                    # section 2.5: 8 sin(2 pi 0.0143 x[mm]); no friction in chapter 2
    - amplitude_N: 8
      spatial_frequency_per_mm: 0.0143
  substeps: 8
  initial_state: {position_m: 0, velocity_m_s: 0}
  reset_between_trials: true

controller:
  type: pid                  # (2.17); thesis silent for the simulation: section 2.6's gains
  kp_V_per_um: 0.045         # per um of error, like chapter 3's gains (stable: wn ~ 253 rad/s, zeta ~ 0.63)
  ki_V_per_um_s: 0.035
  kd_V_s_per_um: 0.0001
  feedforward:
    type: adaptive_ripple    # (2.18) with the estimates of the RLS (2.21)-(2.23) on (2.28)
    ripple_frequency_per_mm: 0.0143   # from the frequency analysis (configs/ch2_identify_ripple.yaml);
                                      # or ripple_frequency_from: <results>/identification.json
    filter: {w0_per_s2: 2400, c1_per_s: 110}   # H_f(s) = 2400 / (s^2 + 110 s + 2400)
    initial_estimate: [0, 1, 0, 0]   # theta(0) = [a b A1 A2]
    initial_covariance: 100000       # P(0) = 1e5 I
    min_gain_estimate: 0.1           # b-hat below this (or non-finite) is not used: the last good one is
    publish_every: 25                # ParameterEstimates on DDS at 100 Hz

trajectory:
  type: minimum_jerk         # (2.29): 0 -> 0.3 m in 3 s
  start_m: 0
  distance_m: 0.3
  move_time_s: 3
  return_to_start: false

learning:
  law: none                  # the learning here is the RLS, per sample, inside the controller

dds:
  domain_id: 0
  stall_timeout_s: 10
  trial_timeout_s: 300

thesis:                      # what iterum reproduce and report.md compare
  chapter: 2
  section: "2.5"
  figures:
    - {label: "adaptive e_RMS / PID alone (order of 1e-2)", source: "section 2.5", value: 0.0316,
       ours: "e_rms@1 / ch2_pid_pmlm::e_rms@1", check: below}
    - {label: "adaptive e_MAX / PID alone (order of 1e-2)", source: "section 2.5", value: 0.0316,
       ours: "e_max@1 / ch2_pid_pmlm::e_max@1", check: below}
    - {label: "final a", source: "Figure 2.11", value: 176.259, unit: 1/s, ours: "summary.json:/final_estimates/a_per_s",
       tolerance: 0.01, note: "0.22 % low for a, b, A1 alike: the P(0) prior one 3 s move cannot outweigh (notes)"}
    - {label: "final b", source: "Figure 2.11", value: 1.433, unit: m/(V s^2),
       ours: "summary.json:/final_estimates/b_m_per_V_s2", tolerance: 0.01}
    - {label: "final A1", source: "Figure 2.11", value: 1.481, unit: m/s^2,
       ours: "summary.json:/final_estimates/A1_m_per_s2", tolerance: 0.01}
    - {label: "final A2", source: "Figure 2.11", value: 0, unit: m/s^2,
       ours: "summary.json:/final_estimates/A2_m_per_s2", tolerance: 0.01}
