# The Cyclone DDS drive node of examples/cyclone_drive as the plant (docs/PLANT-PROTOCOL.md):
# a two-axis stage whose axes run their own position loops, so from the position command
# (mm) to the measured position (mm) axis x is 3600 / (s^2 + 84 s + 3600) and axis y
# 8100 / (s^2 + 54 s + 8100) (drive_io.c). Iterum starts no plant: `iterum run` starts the
# supervisor and the controller and waits for the drive node on the domain. Each axis
# learns its command with the norm-optimal ILC on the model below, tracing a circle of
# radius 10 mm in 1 s from the origin, where the stage rests at each trial's start.
#
#   iterum run examples/cyclone_drive/drive.yaml --domain 7 &
#   build/bin/cyclone_drive --domain 7

experiment:
  name: cyclone_drive
  trials: 5
  timing: lockstep           # real time: --set experiment.timing=realtime, and cyclone_drive --realtime
  sample_time_s: 0.002
  output_unit: mm            # the drive's own unit: positions in mm

signals:
  output: position
  input: command
  input_unit: mm             # a position command to the drive's own loop

plant:
  type: external
  join_timeout_s: 60
  model:                     # x; y below. The drive simulates exactly these (drive_io.c)
    transfer_function:
      numerator: [3600]
      denominator: [1, 84, 3600]
  limits:
    input_max: 20            # the drive clips its command at +-20 mm

controller:
  type: none                 # feedforward learning on the drive's own loop

trajectory:
  type: sinusoid
  start_m: 0
  amplitude: 10              # mm
  period_s: 1.0
  phase_rad: 0               # x = 10 sin, y = 10 - 10 cos below: a circle through the origin

learning:
  law: norm_optimal_ilc
  norm_optimal:
    q_weight: 1
    r_weight: 0.01

axes:
  - name: x
  - name: y
    plant:
      model:
        transfer_function:
          numerator: [8100]
          denominator: [1, 54, 8100]
    trajectory:
      start_m: 10
      phase_rad: -1.5707963267948966

dds:
  domain_id: 0
