# Beyond the thesis: two axes. An XY stage whose axes are second-order LTI drives of their own
# (x: 60 rad/s, well damped; y: a lighter, livelier axis, 90 rad/s, damping 0.3), tracing a circle
# of radius 10 mm in 2 s that starts at rest at the origin (x = 10 sin, y = 10 - 10 cos). Each axis learns its own input with the norm-optimal ILC on its own
# model (independent per-axis ILC): one plant node and one controller node serve both axes, one
# trial record carries both. e_max/e_rms in trials.csv are over both axes, then each axis' own.

experiment:
  name: xy_lti_ilc
  trials: 10
  timing: lockstep
  sample_time_s: 0.002
  output_unit: mm            # the LTI plants' own unit: their outputs are positions in mm

signals:
  output: position
  input: drive
  input_unit: A              # a current command (a label: the models are in their own units)

plant:
  type: lti
  transfer_function:         # x: 3600 / (s^2 + 84 s + 3600)
    numerator: [3600]
    denominator: [1, 84, 3600]
  reset_between_trials: true

controller:
  type: none                 # feedforward learning on the open loop (as chapter 6)

trajectory:
  type: sinusoid
  start_m: 0
  amplitude: 10              # mm
  period_s: 2.0
  phase_rad: 0               # x = 10 sin(2 pi t / 2 s)

learning:
  law: norm_optimal_ilc
  norm_optimal:
    q_weight: 1
    r_weight: 0.01

axes:
  - name: x
  - name: y
    plant:
      transfer_function:     # y: 8100 / (s^2 + 54 s + 8100)
        numerator: [8100]
        denominator: [1, 54, 8100]
    trajectory:
      start_m: 10            # mm: y = 10 - 10 cos(2 pi t / 2 s)
      phase_rad: -1.5707963267948966

dds:
  domain_id: 0
