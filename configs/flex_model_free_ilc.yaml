# Beyond the thesis: the two-inertia flexible drive, the standard ILC benchmark
# (IterativeLearningControl2.jl's double_mass_model: Jm = Jl = 1, k = 100, c = 1, scaled here to a
# belt-driven linear stage): motor carriage 2 kg and load carriage 2 kg joined by a 1e5 N/m belt,
# resonance sqrt(k (1/m_m + 1/m_l)) = 316 rad/s (50.3 Hz), motor-side antiresonance sqrt(k / m_l) =
# 224 rad/s (35.6 Hz), coupling damping ratio c / (2 sqrt(k mu)) = 0.047. Only the load is measured
# (non-collocated): the PD closes on the load position, at a crossover near 2 Hz, so the
# resonance is gain-stabilised (|loop| about 0.4 there). A fast point-to-point move excites the
# flexible mode; the model-free gradient ILC (Huo et al., IFAC 2019) learns the reference offset
# with no model: G^T e measured by two probe trials per iteration (the mean of the offset, then
# the mean plus alpha times the time-reversed error), u_{i+1} = u_i + (beta / alpha) T (y_2 - y_1).
# On this linear drive that is exactly the gradient ILC (flex_gradient_ilc.yaml) at the same beta,
# at three trials per iteration. The same drive, loop and move as flex_filtered_ilc.yaml.

experiment:
  name: flex_model_free_ilc
  trials: 88                 # 1 + 3 x 29: 30 learning trials (1, 4, ..., 88), each iteration two probe trials
  timing: lockstep           # deterministic: bit-identical to --mode inprocess
  sample_time_s: 0.001       # 1 kHz, as the thesis' LTI configs' servo rate
  output_unit: um

plant:
  type: two_inertia
  two_inertia:
    motor_mass_kg: 2         # motor carriage, or rotor and pulley reflected to the belt
    load_mass_kg: 2          # Jm = Jl, as double_mass_model
    stiffness_N_per_m: 1.0e5 # a 25 mm steel-cord belt over about 1 m of span
    coupling_damping_N_s_per_m: 30   # zeta = 0.047 of the flexible mode
    motor_damping_N_s_per_m: 10      # viscous friction, as the PMLM's 10 N s/m
    load_damping_N_s_per_m: 5
    force_gain_N_per_V: 50   # current amplifier 1 A/V, force constant 50 N/A
  travel_m: 0.5
  limits:
    input_max: 10            # V: the +-10 V analogue command
    force_N: 500             # the amplifier's current limit, 10 A
  initial_state:
    position_m: 0
    velocity_m_s: 0
  reset_between_trials: true # ILC's identical initial condition

controller:
  type: pid                  # PD on the load position (the only sensor), u = kp e + kd de/dt
  kp_V_per_um: 4.0e-6        # 4 V/m: PD zero at 4 rad/s
  kd_V_s_per_um: 1.0e-6      # 1 V s/m: crossover about 13 rad/s (2 Hz), phase margin about 70 deg

trajectory:
  type: minimum_jerk         # (2.29): 0 -> 10 mm in 0.15 s and back, T_p = 0.3 s
  start_m: 0
  distance_m: 0.01
  move_time_s: 0.15
  return_to_start: true

learning:
  law: model_free_ilc        # on the reference offset, no model
  accept: asymptotic         # iterum check: asymptotic only: 1 - beta |T|^2 is within 1e-3 of 1 where the loop passes
                             # little, and the probes measure the real loop (verdicts_hold: e_RMS rose by 6e-5 of itself
                             # over some 40 of 300 learning iterations, then fell again)
  target: reference
  model_free:
    alpha: 1                 # probes of the error's size (<= 3.5 mm against a 10 mm move): linear drive, exact
    beta: 1.5                # as flex_gradient_ilc: monotonic below 2 / sup|T|^2

dds:
  domain_id: 0
