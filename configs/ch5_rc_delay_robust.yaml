# Thesis section 5.4.3: the new repetitive control with the delay mis-modelled by 40 %
# (2.8 s assumed, 2 s true) and measurement noise. Thesis: still converges, to about
# e_MAX 0.155 / e_RMS 0.054 at cycle 30.

experiment:
  name: ch5_rc_delay_robust
  trials: 30                 # cycles (periods) of the reference
  timing: lockstep           # (5.3) reads the two previous periods at each boundary
  sample_time_s: 0.01        # thesis silent; 0.01 s reproduces its cycle-1 and mismatch figures (REPRODUCTION.md)
  output_unit: "1"           # the plant's own unit

plant:
  type: lti
  transfer_function:         # (5.40)
    numerator: [25]
    denominator: [1, 10, 25]
  input_delay_s: 2           # e^{-2s}
  reset_between_trials: false  # repetitive control: the state carries over from period to period
  measurement_noise:         # section 5.4.3: noise of unstated level; sigma = 0.01, seeded
    std_dev_m: 0.01
    seed: 1

controller:
  type: none                 # RC acts on the plant directly (the thesis' analysis uses the plant's matrices)

trajectory:
  type: sinusoid             # section 5.4: a sinusoid of period 4 s
  start_m: 0                 # offset
  amplitude: 1               # thesis silent; 1 gives its cycle-1 e_MAX 1.83 / e_RMS 1.05
  period_s: 4

learning:
  law: repetitive_control
  accept: asymptotic         # (5.3) has no filter: with the 40 % delay error up to 7.99 over 30 periods, within the guard (10)
  repetitive:
    gain: 0.4                # gamma
    assumed_delay_s: 2.8     # 40 % over the true 2 s (section 5.4.3)
    initial_input: reference # thesis silent; the reference itself as cycle 1's input gives 1.83 / 1.05

dds:
  domain_id: 0

thesis:                      # what iterum reproduce and report.md compare
  chapter: 5
  section: "5.4"
  figures:
    - {label: "2.8 s assumed + noise, cycle 30 e_MAX", source: "section 5.4", value: 0.155, ours: "e_max@30"}
    - {label: "2.8 s assumed + noise, cycle 30 e_RMS", source: "section 5.4", value: 0.054, ours: "e_rms@30"}
