# Your own drive as the plant (docs/PLANT-PROTOCOL.md): iterum run starts the supervisor and the
# controller and waits for a drive node on the DDS domain; the config declares what the drive is.
# Copy and adapt: the sample time, the trial, the model (or none), the limits.

experiment:
  name: external_drive
  trials: 10
  timing: realtime           # a real axis does not wait between samples
  sample_time_s: 0.001
  output_unit: "1"

plant:
  type: external
  join_timeout_s: 120        # how long iterum run waits for the drive node
  model:                     # for iterum check and the model-based laws; leave out if you have none
    poles:                   # a position loop of 50 rad/s, critically damped
      gain: 2500
      list: [-50, -50]
  limits:
    input_max: 10            # the drive's command limit, in its own unit

controller:
  type: none                 # the drive closes its own position loop; Iterum learns its command

trajectory:
  type: sinusoid
  start_m: 0
  amplitude: 1
  period_s: 1.0

learning:
  law: filtered_ilc          # needs no model: L = gain, Q-filtered
  accept: asymptotic         # iterum check: at most 1.03 growth over 10 trials (below 19.6 Hz: monotonic)
  target: feedforward
  filtered:
    gamma_p: 0.5
    lead: 1
    q_filter:
      order: 2
      cutoff_hz: 20

dds:
  domain_id: 0
