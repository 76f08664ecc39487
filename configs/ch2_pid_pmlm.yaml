# Thesis section 2.5, Figure 2.9: the PID alone on the reduced model, the baseline against
# which configs/ch2_rls_pmlm.yaml's adaptive feedforward is compared.

experiment:
  name: ch2_pid_pmlm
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

trajectory:
  type: minimum_jerk         # (2.29): 0 -> 0.3 m in 3 s
  start_m: 0
  distance_m: 0.3
  move_time_s: 3
  return_to_start: false

learning:
  law: none

dds:
  domain_id: 0
  stall_timeout_s: 10
  trial_timeout_s: 300

thesis:                      # the PID-alone baseline of section 2.5 (the thesis gives no figure)
  chapter: 2
  section: "2.5"
  figures: []
