# Thesis section 6.4, injection-moulding ram (6.45): pure P-type ILC on the input, gain 0.5 (Figures 6.5-6.7);
# scenario: model error plus measurement noise (Figure 6.3).

experiment:
  name: ch6_pure_ilc_noise
  trials: 20
  timing: lockstep
  sample_time_s: 0.005       # section 6.4: T = 0.005 s, zero-order hold
  output_unit: "1"

plant:
  type: lti
  poles:                     # (6.45): 2.144e11 / ((s + 125)(s + 1138)((s + 383)^2 + 1135^2))
    gain: 2.144e11
    list: [-125, -1138, [-383, 1135]]
  measurement_noise:         # thesis silent on the level: sigma = 0.01 (1 % of the set-point), seeded
    std_dev_m: 0.01
    seed: 42
  reset_between_trials: true  # cycle-to-cycle learning from the same initial state

controller:
  type: none                 # pure feedforward learning (Remark 6.1)

trajectory:
  type: step                 # thesis silent; a unit set-point from rest, y_d = 1 from the first sample on
  start_m: 0
  amplitude: 1
  step_time_s: 0.005
  duration_s: 1.0            # N = 200 samples: one period of sin(0.0314 t)

learning:
  law: p_type_ilc
  target: feedforward        # the input, as the predictive law
  gain: 0.5                  # Figures 6.5-6.7
  shift_steps: 1             # aligned with the plant's relative degree (1 after ZOH)

dds:
  domain_id: 0

thesis:                      # the P-type baseline the predictive ILC is compared with
  chapter: 6
  section: "6.4"
  figures: []
