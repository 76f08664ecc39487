# Beyond the thesis: the two-inertia flexible drive, the standard ILC benchmark
# (IterativeLearningControl2.jl's double_mass_model: Jm = Jl = 1, k = 100, c = 1, scaled here to a
# belt-driven linear stage): motor carriage 2 kg and load carriage 2 kg joined by a 1e5 N/m belt,
# resonance sqrt(k (1/m_m + 1/m_l)) = 316 rad/s (50.3 Hz), motor-side antiresonance sqrt(k / m_l) =
# 224 rad/s (35.6 Hz), coupling damping ratio c / (2 sqrt(k mu)) = 0.047. Only the load is measured
# (non-collocated): the PD closes on the load position, at a crossover near 2 Hz, so the
# resonance is gain-stabilised (|loop| about 0.4 there). A fast point-to-point move excites the
# flexible mode; the norm-optimal ILC (Amann, Owens, Rogers 1996) learns the reference offset:
# each trial's offset minimises q |e_{i+1}|^2 + r |du|^2 on the loop's linear part (the drive
# under its PD, as iterum check computes its impulse response, realised as a state-space model
# by Ho and Kalman's method), solved by a Riccati feedback and a costate pass in O(N). The same
# drive, loop and move as flex_filtered_ilc.yaml, flex_gradient_ilc.yaml, flex_model_free_ilc.yaml.

experiment:
  name: flex_norm_optimal_ilc
  trials: 30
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
  law: norm_optimal_ilc      # on a feedback loop: the reference offset, the model = the loop's linear part
  norm_optimal:
    q_weight: 1
    r_weight: 0.01           # iterum check: monotonic, r / (|T|^2 + r) per frequency; smaller learns faster where
                             # |T| is large, and nothing is learned above the resonance where |T| -> 0

dds:
  domain_id: 0
