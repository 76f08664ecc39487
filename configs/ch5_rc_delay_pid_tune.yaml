# Issue 20, item 6 (not the thesis'): chapter 4's procedure (learn, fit, validate) with chapter 5's
# learner on chapter 5's plant. Phase 1, cycles 1-30: the new repetitive control (5.3) with the
# time-shift block on G(s) = 25 / (s + 5)^2 e^{-2s} (5.40), exactly as ch5_rc_delay.yaml. Phase 2,
# after cycle 30: the least-squares PID of (4.8)-(4.12) from e and the RC's learned input (PID1 is
# none here: the RC acts on the plant alone, so Delta-u is the whole learned input), and the same fit
# with the delay compensated (e read N = 200 samples later, the error that input first moves: not a
# runnable controller, a measure of what the delay does to the fit). Phase 3, trials 31-33: the
# tuned PID alone on the sinusoid, then PID1 (no control) and the tuned PID on a constant set-point.
# The output is unitless: the PID's "um" are 1e-6 output units (the gains are per micro-unit).

experiment:
  name: ch5_rc_delay_pid_tune
  task: tune_pid
  trials: 33                 # 30 RC cycles + 3 validation trials (tuning.ilc_trials + 3)
  timing: lockstep
  sample_time_s: 0.01        # as ch5_rc_delay.yaml
  output_unit: "1"           # the plant's own unit

plant:
  type: lti
  transfer_function:         # (5.40)
    numerator: [25]
    denominator: [1, 10, 25]
  input_delay_s: 2           # e^{-2s}
  reset_between_trials: false  # repetitive control: the state carries over from period to period

controller:
  type: none                 # PID1 = 0: the RC acts on the plant directly, as in chapter 5

trajectory:
  type: sinusoid             # section 5.4: a sinusoid of period 4 s
  start_m: 0
  amplitude: 1               # as ch5_rc_delay.yaml
  period_s: 4

tuning:
  ilc_trials: 30             # the RC's cycles, as ch5_rc_delay.yaml
  steps_m: [1.0]             # one set-point held the whole period: with a 2 s delay, a step inside a
  step_hold_s: 4             # 4 s trial shows little response; trials 32-33 regulate to 1 instead

learning:
  law: repetitive_control
  accept: asymptotic         # as ch5_rc_delay.yaml
  repetitive:
    gain: 0.4                # gamma
    assumed_delay_s: 2       # L-bar: exact; N-bar = T - N
    initial_input: reference # as ch5_rc_delay.yaml

dds:
  domain_id: 0
