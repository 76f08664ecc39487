# Thesis section 3.4.3, RBF-ILC combined scheme (Figure 3.1, (3.9)): x'_d = x_d + x_RBF + x_ILC.
# The RBF adapts per sample in the controller; the P-type ILC learns once per trial.

experiment:
  name: ch3_rbf_ilc_pmlm
  trials: 20                 # thesis Figures 3.8/3.9 show 20 cycles
  timing: lockstep           # deterministic: bit-identical to --mode inprocess
  sample_time_s: 0.0005      # thesis silent; 2 kHz: what the RBF-only trial-1 figure implies (REPRODUCTION.md)
  output_unit: um

plant:
  type: pmlm                 # LD 3810, thesis (3.10) with Table 2.1 parameters
  force_constant_N_per_A: 130
  resistance_ohm: 16.8
  back_emf_V_s_per_m: 123
  mass_kg: 5.4
  inductance_H: 0.0174       # Table 2.1; unused: (3.10) ignores the electrical lag (tau_e = 1.03 ms)
  electrical_dynamics: false # section 3.3 drops the electrical response, as (3.10) does
  travel_m: 2.054            # Table 2.1 length of travel
  limits:                    # enforced by the plant, counted per trial (LD3810 data sheet)
    input_max: 320           # V, continuous working voltage
    force_N: 1300            # peak force
    end_stops_m: [-0.1, 1.954]  # 2054 mm of travel; the moves start 100 mm from the lower stop
  friction:                  # (3.55), section 3.4: f_c = 10 N, f_v = 10 N (per m/s)
    coulomb_N: 10
    viscous_N_s_per_m: 10
  ripple:                    # section 3.4: 8.5 sin(2 pi x / 71200 um)
    amplitude_N: 8.5
    period_m: 0.0712
  substeps: 8                # thesis silent: RK4, 8 steps per sample (50 us); 4 and 16 agree within 0.01 um
  initial_state:             # thesis silent: at rest at the start of the move
    position_m: 0
    velocity_m_s: 0
  reset_between_trials: true # thesis silent; ILC's identical-initial-condition assumption

controller:
  type: pid                  # section 3.4 standard controller, u = PD(x'_d - x) + u_ff (ki = 0)
  kp_V_per_um: 0.15          # k'_p (Ziegler-Nichols), per um of error
  kd_V_s_per_um: 0.00024     # k'_d, per um/s of error rate (backward difference)
  feedforward:               # inverse of the linear model (2.10), from Table 2.1
    type: inverse_model
    a_per_s: 176.2566        # (2.8) K_f K_e / (R M)
    b_m_per_V_s2: 1.433      # (2.9) K_f / (R M)

trajectory:
  type: minimum_jerk         # (2.29), 0 -> 0.3 m in 3 s, then back: T_p = 6 s (Figure 3.4)
  start_m: 0                 # (2.29): x_b = 0 m
  distance_m: 0.3            # (2.29): x_f = 0.3 m (Figure 3.4's travel is not given in ch. 3)
  move_time_s: 3             # t_f - t_b = 3 s; direction change at 3 s
  return_to_start: true

learning:
  law: rbf_ilc               # (3.9)
  accept: asymptotic         # no Q-filter in the thesis: 1.0027 per trial near 1829 rad/s (<= 1.05 over 20 trials)
  gain: 0.15                 # ILC K, as in the ILC-only scheme "for a fair comparison"
  shift_steps: 1             # e_i(t+1) in (3.8)
  rbf:
    centres: 101             # L = 101, d = 0.06 s
    spread_s: 0.042          # sigma, section 3.4.1
    gain: 0.015              # gamma of (3.6), per sample

dds:
  domain_id: 0
  transport: shm_udp         # shared memory + UDPv4 on 127.0.0.1 only; "udp": loopback UDP only
  stall_timeout_s: 10        # a node that hears nothing for this long reports the silent peer
  trial_timeout_s: 300

thesis:                      # what iterum reproduce and report.md compare
  chapter: 3
  section: "3.4"
  figures:
    - {label: "RBF-ILC beats RBF-only at trial 20: e_RMS ratio", source: "section 3.4.3", value: 1,
       ours: "e_rms@20 / ch3_rbf_pmlm::e_rms@20", check: below}
    - {label: "RBF-ILC beats ILC-only at trial 20: e_RMS ratio", source: "section 3.4.3", value: 1,
       ours: "e_rms@20 / ch3_ilc_pmlm::e_rms@20", check: below}
    - {label: "RBF-ILC beats ILC-only at trial 20: e_MAX ratio", source: "section 3.4.3", value: 1,
       ours: "e_max@20 / ch3_ilc_pmlm::e_max@20", check: below}
