# Section 3.4's motor loop with the model-free gradient ILC (Huo, Freeman and Liu, IFAC 2019;
# IterativeLearningControl2.jl's ModelFreeILC) on the reference: no model of the loop is given.
# Each ILC iteration is three trials: the learning trial with the offset a_k, a probe with its
# mean a_hat, a probe with a_hat + alpha T e_k (T: time reversal); then
# a_{k+1} = a_k + (beta / alpha) T (y_3 - y_2) = a_k + beta G^T e_k on the loop's linear part.
# trials.csv's rollout column says which trial is which; the learning trials' e_RMS is the
# run's figure of merit. Not in the thesis.

experiment:
  name: ch3_model_free_ilc_pmlm
  trials: 61                 # 1 + 3 x 20: 20 ILC iterations of three trials each, ending on a learning trial
  timing: lockstep           # required: each step learns from the trial just finished (its probes)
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
  law: model_free_ilc        # a_{k+1} = a_k + (beta / alpha) T (y(a_hat + alpha T e_k) - y(a_hat))
  accept: asymptotic         # iterum check: asymptotic only: the linear part contracts within 1e-3 of 1 near Nyquist,
                             # and the probes measure the real motor (friction, ripple), not that model
  target: reference          # as (3.8): the drive's users change the reference
  model_free:
    alpha: 1.0               # the probe a_hat + T e_k: as large as the error (<= 20 um against 0.3 m moves), so
                             # friction and ripple barely differ between the probes, yet far above rounding
    beta: 1.0                # |G| ~ 1 at low frequency: that error goes in one iteration; below iterum check's
                             # 2 / sup|G|^2 = 1.13 (the loop's resonance, |G| = 1.33): monotonic on the linear part

dds:
  domain_id: 0
  transport: shm_udp         # shared memory + UDPv4 on 127.0.0.1 only; "udp": loopback UDP only
  stall_timeout_s: 10        # a node that hears nothing for this long reports the silent peer
  trial_timeout_s: 300

