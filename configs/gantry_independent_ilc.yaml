# The thesis' future work (section 7.2), built: an H-type gantry. Two LD3810 axes (thesis Table
# 2.1, (3.10)) carry a 0.6 m cross beam with a 2 kg load a quarter of the way towards axis y1;
# the flexures between beam and carriages let the beam yaw (plant/gantry_plant.hpp). The axes'
# ripple phases differ (their magnet tracks are not aligned) and so do their frictions: with
# the same reference the carriages run apart, and the beam skews.
#
# Each axis runs chapter 3's standard controller (PD + inverse-model feedforward of one bare
# LD3810: the beam's mass is the learner's to find) and learns its reference with the filtered
# ILC on its own error only (independent per-axis ILC): gantry_cross_coupled_ilc.yaml with
# its learning.cross_coupling left out, the baseline of its synchronisation error.

experiment:
  name: gantry_independent_ilc
  trials: 20
  timing: lockstep
  sample_time_s: 0.0005
  output_unit: um

plant:
  type: pmlm                 # each axis' motor and carriage: LD 3810, Table 2.1
  force_constant_N_per_A: 130
  resistance_ohm: 16.8
  back_emf_V_s_per_m: 123
  mass_kg: 5.4               # the carriage; the beam and load are the gantry's
  electrical_dynamics: false
  travel_m: 2.054
  limits:
    input_max: 320
    force_N: 1300
    end_stops_m: [-0.1, 1.954]
  friction: {coulomb_N: 10, viscous_N_s_per_m: 10}
  ripple: {amplitude_N: 8.5, period_m: 0.0712, phase_rad: 0}
  substeps: 8
  reset_between_trials: true

gantry:
  beam_length_m: 0.6         # between the rails
  beam_mass_kg: 4            # J_b = m_b L^2 / 12 (uniform beam)
  load_mass_kg: 2            # the cross carriage and tool
  load_position_m: 0.15      # towards y1: y1 carries more
  yaw_stiffness_N_m_per_rad: 1.0e5   # flexures: the free yaw mode near 33 Hz
  yaw_damping_N_m_s_per_rad: 20

controller:
  type: pid
  kp_V_per_um: 0.15
  kd_V_s_per_um: 0.00024
  feedforward: {type: inverse_model, a_per_s: 176.2566, b_m_per_V_s2: 1.433}

trajectory:
  type: minimum_jerk
  start_m: 0
  distance_m: 0.3
  move_time_s: 3
  return_to_start: true

learning:
  law: filtered_ilc
  target: reference
  filtered:
    gamma_p: 0.15
    lead: 1
    q_filter: {order: 2, cutoff_hz: 200}

axes:
  - name: y1
  - name: y2
    plant:
      friction: {coulomb_N: 14, viscous_N_s_per_m: 12}
      ripple: {amplitude_N: 8.5, period_m: 0.0712, phase_rad: 2.0}

dds:
  domain_id: 0
  transport: shm_udp
  stall_timeout_s: 10
  trial_timeout_s: 300
