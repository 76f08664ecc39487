# Thesis section 5.4.2: the new repetitive control (5.3) with the time-shift block of
# Figure 5.2 on the time-delay plant G(s) = 25 / (s + 5)^2 e^{-2s} (5.40), delay known
# exactly. Thesis: e_MAX 1.83, e_RMS 1.05 in cycle 1 -> 0.021 / 0.014 at cycle 30.

experiment:
  name: ch5_rc_delay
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

controller:
  type: none                 # RC acts on the plant directly (the thesis' analysis uses the plant's matrices)

trajectory:
  type: sinusoid             # section 5.4: a sinusoid of period 4 s
  start_m: 0                 # offset
  amplitude: 1               # thesis silent; 1 gives its cycle-1 e_MAX 1.83 / e_RMS 1.05
  period_s: 4

learning:
  law: repetitive_control
  accept: asymptotic         # (5.3) has no filter: high harmonics grow every two periods (<= 2.03 over 30 periods, iterum check)
  repetitive:
    gain: 0.4                # gamma
    assumed_delay_s: 2       # L-bar: exact; N-bar = T - N
    initial_input: reference # thesis silent; the reference itself as cycle 1's input gives 1.83 / 1.05

dds:
  domain_id: 0

thesis:                      # what iterum reproduce and report.md compare
  chapter: 5
  section: "5.4"
  figures:
    - {label: "new RC, exact delay, cycle 1 e_MAX", source: "section 5.4", value: 1.83, ours: "e_max@1"}
    - {label: "cycle 1 e_RMS", source: "section 5.4", value: 1.05, ours: "e_rms@1"}
    - {label: "cycle 30 e_MAX", source: "section 5.4", value: 0.021, ours: "e_max@30"}
    - {label: "cycle 30 e_RMS", source: "section 5.4", value: 0.014, ours: "e_rms@30"}
