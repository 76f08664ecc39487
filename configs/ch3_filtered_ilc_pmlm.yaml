# Section 3.4's ILC-only scheme with the Q-filter every practical ILC has (Bristow, Tharayil
# and Alleyne, IEEE CSM 2006): u_{i+1} = Q (u_i + L e_i), L = K e(t + 1) as in (3.8) with the
# thesis' K = 0.15, Q a 2nd-order zero-phase Butterworth at 200 Hz (iterum check: monotonic
# below 666 Hz). Not in the thesis: the unfiltered law (ch3_ilc_pmlm.yaml) is only
# asymptotically convergent (|1 - K G| = 1.0027 near 1829 rad/s), this one contracts every trial.

experiment:
  name: ch3_filtered_ilc_pmlm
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
  law: filtered_ilc          # u_{i+1} = Q (u_i + L e_i)
  target: reference          # as (3.8): the drive's users change the reference
  filtered:
    gamma_p: 0.15            # L: the thesis' K of section 3.4.2
    lead: 1                  # e_i(t + 1) of (3.8)
    q_filter:                # Q: zero phase over the trial; content above the cutoff is not learned
      order: 2
      cutoff_hz: 200         # below iterum check's 666 Hz bound, with margin for the nonlinear terms

dds:
  domain_id: 0
  transport: shm_udp         # shared memory + UDPv4 on 127.0.0.1 only; "udp": loopback UDP only
  stall_timeout_s: 10        # a node that hears nothing for this long reports the silent peer
  trial_timeout_s: 300

