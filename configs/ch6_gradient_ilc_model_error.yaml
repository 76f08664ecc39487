# Beyond the thesis: gradient ILC (IterativeLearningControl2.jl's GradientILC) on chapter 6's
# injection-moulding ram (6.45): u_{i+1} = u_i + beta G^T e_i, G^T e by the adjoint model run
# backwards (O(N)), designed on the identified model (6.46) of chapter 6's model-error
# scenario, as the predictive ILC of ch6_pilc_model_error.yaml is.

experiment:
  name: ch6_gradient_ilc_model_error
  trials: 20
  timing: lockstep
  sample_time_s: 0.005       # section 6.4: T = 0.005 s, zero-order hold
  output_unit: "1"

plant:
  type: lti
  poles:                     # (6.45): 2.144e11 / ((s + 125)(s + 1138)((s + 383)^2 + 1135^2))
    gain: 2.144e11
    list: [-125, -1138, [-383, 1135]]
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
  law: gradient_ilc          # u_{i+1} = u_i + beta G_nominal^T e_i
  gradient:
    beta: 0.75               # about 1 / |G conj(G_nominal)| at low frequencies (1.33): iterum check: monotonic, 0.97 per trial (the slow high frequencies)
    nominal_model:           # (6.46): the identified model, far from (6.45)
      poles:
        gain: 2.0e11
        list: [-100, -1100, [-383, 1135]]

dds:
  domain_id: 0

