# Beyond the thesis: norm-optimal ILC (Amann, Owens and Rogers 1996) on chapter 6's
# injection-moulding ram (6.45), the plant and step of ch6_gradient_ilc_none.yaml so the two
# compare: u_{i+1} minimises q |e_{i+1}|^2 + r |u_{i+1} - u_i|^2 on the exact model, solved
# causally (a Riccati feedback and a costate pass, O(N)). On the exact model with s = 0 it is
# monotonic for any r > 0, the factor r / (q |G|^2 + r) per frequency: r small against the
# smallest |G|^2 learns fast.

experiment:
  name: ch6_norm_optimal_ilc_none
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
  law: norm_optimal_ilc      # u_{i+1} = argmin q |e_{i+1}|^2 + r |du|^2 on the exact model
  norm_optimal:
    q_weight: 1
    r_weight: 0.01           # iterum check: monotonic, 0.196 per trial (worst frequency; |G|^2 >= 0.041);
                             # e_RMS 0.0097 after one update (gradient ILC: 0.64), rounding level by trial 18
    s_weight: 0              # no input weight: the error goes to zero, not to a biased fixed point
    nominal_model:           # the plant's own (6.45), written out (the default when absent)
      poles:
        gain: 2.144e11
        list: [-125, -1138, [-383, 1135]]

dds:
  domain_id: 0
