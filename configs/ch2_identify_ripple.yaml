# Thesis section 2.3: identify the force ripple's spatial frequency. The PMLM is jogged
# at a constant 1 mm/s under feedback; the control signal, put on a uniform position grid,
# shows the ripple in its spectrum. Simulated ripple: section 2.5's 8 sin(2 pi 0.0143 x[mm]).

experiment:
  name: ch2_identify_ripple
  task: identify_ripple
  trials: 1
  timing: lockstep
  sample_time_s: 0.002       # thesis silent; 500 Hz is plenty at 1 mm/s (0.002 um per sample)
  output_unit: um

plant:
  type: pmlm                 # LD 3810, reduced model (2.10) of section 2.5: no friction
  force_constant_N_per_A: 130
  resistance_ohm: 16.8
  back_emf_V_s_per_m: 123
  mass_kg: 5.4
  electrical_dynamics: false
  travel_m: 2.054
  limits:                    # enforced by the plant, counted per trial (LD3810 data sheet)
    input_max: 320           # V, continuous working voltage
    force_N: 1300            # peak force
    end_stops_m: [-0.1, 1.954]  # 2054 mm of travel; the moves start 100 mm from the lower stop
  ripple:
    - amplitude_N: 8           # section 2.5: 8 sin(2 pi 0.0143 x[mm])
      spatial_frequency_per_mm: 0.0143
  substeps: 4
  initial_state:
    position_m: 0.1          # where the jog starts (trajectory.start_m)
  reset_between_trials: true

controller:
  type: pid                  # a PD; any stabilising loop will do, the ripple shows in u
  kp_V_per_um: 0.02          # softer than ch. 3's 0.15 so 500 Hz is ample (zeta ~ 1.4)
  kd_V_s_per_um: 0.0002
  feedforward:
    type: inverse_model
    a_per_s: 176.2566        # (2.8)
    b_m_per_V_s2: 1.433      # (2.9)

trajectory:
  type: constant_velocity    # section 2.3: "a constant and low velocity of say 1 mm/s"
  start_m: 0.1
  velocity_m_s: 0.001
  duration_s: 360            # 360 mm: five ripple periods after the settle time

identification:
  spacing_m: 0.0001          # 0.1 mm grid
  settle_s: 5                # skip the start-up transient
  peaks: 3                   # dominant frequency and the next two
  zero_pad_factor: 8

learning:
  law: none

dds:
  domain_id: 0
  stall_timeout_s: 10
  trial_timeout_s: 300

thesis:                      # what iterum reproduce and report.md compare
  chapter: 2
  section: "2.3"
  figures:
    - {label: dominant spatial frequency of the ripple, source: "section 2.3", value: 0.0143, unit: /mm,
       ours: "identification.json:/dominant_frequency_per_mm", tolerance: 0.01}
    - {label: next peak relative to the dominant one, source: "section 2.3, one harmonic simulated", value: 0.1,
       ours: "identification.json:/peaks/1/amplitude_V / identification.json:/peaks/0/amplitude_V", check: below,
       note: "window side lobes; the simulated ripple has one harmonic"}
