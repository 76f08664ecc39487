# Beyond the thesis: the filtered ILC u_{i+1} = Q (u_i + L e_i) with L = gamma times the inverse of
# the model (Tomizuka's ZPETC where a zero lies outside the unit circle; (6.45) sampled at 5 ms has
# none, so L is the exact inverse: L G = I on the lifted window) on chapter 6's injection-moulding
# ram, the exact model, no Q: the error shrinks by 1 - gamma = 0.5 every trial (iterum check: 0.5).

experiment:
  name: ch6_model_inverse_ilc_none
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
  law: filtered_ilc
  target: feedforward        # the ram's input, as the gradient and predictive ILC
  filtered:
    l_filter: model_inverse  # of the plant's own model
    gamma_p: 0.5             # 1 would learn the window in one trial

dds:
  domain_id: 0
