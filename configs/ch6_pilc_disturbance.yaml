# Thesis section 6.4, injection-moulding ram (6.45): predictive ILC (6.20), h = 4, gamma = 0.05;
# scenario: model error, noise and the repetitive disturbance sin(0.0314 t) (Figure 6.4).

experiment:
  name: ch6_pilc_disturbance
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
  output_disturbance:        # sin(0.0314 t), t the sample index: 0.0314 / 0.005 s = 6.28 rad/s
    amplitude: 1
    frequency_rad_s: 6.28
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
  law: predictive_ilc
  predictive:
    horizon: 4               # h, section 6.4
    gamma: 0.05              # section 6.4
    solver: dense            # N = 200: the dense lifted inverse is fastest here (riccati: O(N))
    nominal_model:           # (6.46): the identified model, far from (6.45)
      poles:
        gain: 2.0e11
        list: [-100, -1100, [-383, 1135]]

dds:
  domain_id: 0

thesis:                      # what iterum reproduce and report.md compare
  chapter: 6
  section: "6.4"
  figures:
    - {label: "disturbance: predictive ILC converges, e_RMS(20) / e_RMS(1)", source: "section 6.4", value: 0.05,
       ours: "e_rms@20 / e_rms@1", check: below}
    - {label: "disturbance: predictive beats the P-type at trial 10 (e_RMS ratio)", source: "Figures 6.4-6.7", value: 1,
       ours: "e_rms@10 / ch6_pure_ilc_disturbance::e_rms@10", check: below,
       note: "h = 4 shrinks every error component by about 2/3 per trial; the aligned P-type is faster at low frequencies (notes)"}
    - {label: "disturbance: predictive beats the P-type at trial 20 (e_RMS ratio)", source: "Figures 6.4-6.7", value: 1,
       ours: "e_rms@20 / ch6_pure_ilc_disturbance::e_rms@20", check: below,
       note: "with measurement noise or a disturbance both laws end at the same floor, ratio about 1"}
