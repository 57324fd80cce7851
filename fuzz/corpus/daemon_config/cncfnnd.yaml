# cncfnnd example configuration: the default, runs on the embedded simulation.
# Every key is required; unknown keys are errors. Units are in the key names.

loop:
  period_us: 1000            # real-time loop period

rt:
  enabled: true              # try SCHED_FIFO, mlockall, CPU affinity
  required: false            # true: refuse to run without them
  priority: 80               # SCHED_FIFO priority 1..99
  cpu: 1                     # CPU for the loop thread, -1 = any
  lock_memory: true
  prefault_stack_kib: 256

hal:
  force_source: emulated     # emulated | socketcan
  cnc: sim_fanuc             # sim_fanuc | socketcan
  can:                       # socketcan backends (docs/can-protocol.md)
    interface: vcan0
    force_id: 272           # 0x110 (the strict reader takes decimal)
    override_id: 288        # 0x120
    status_id: 304          # 0x130
    heartbeat_base_id: 1792 # 0x700; heartbeat ID = base + node
    daemon_node: 1
    dynamometer_node: 16     # 0x10
    gateway_node: 32         # 0x20
    force_timeout_us: 5000
    status_timeout_us: 20000
    heartbeat_timeout_us: 350000   # 0 = not monitored
    heartbeat_period_us: 100000
    max_counter_delta: 3
    max_frames_per_read: 256

simulation:                  # the machine behind the emulated/sim_fanuc backends
  scenario: default          # "default": the paper's set-up (sim::default_scenario); or a scenario file, relative to this file
  seed: 1
  repeat: true               # start the program again when it completes
  restart_pause_s: 0.5
  faults: []                 # injected sensor faults of the emulated backend, e.g.
  #  - {kind: stale, start_s: 10, duration_s: 1, value: 0}
  #    kinds: stale | flatline | rail | wrong_channel | nan | force_scale (value = factor)

conditioning:                # raw samples -> controlled force
  mode: tooth_peak           # tooth_peak | tooth_mean | lowpass
  spindle_rpm: 1200          # with teeth: the tooth period; must match the machine
  teeth: 2
  lowpass_cutoff_hz: 10      # lowpass only

controller:
  type: fnn                  # fnn | fuzzy | pi | constant
  reference_n: 750
  period_us: 8000            # controller step (one PMC scan); multiple of loop.period_us
  checkpoint_period_s: 1.0   # healthy learning this long -> "last good model"
  fnn:
    tnorm: min               # min | product
    membership: gaussian     # gaussian | fnn5 (Lee-Teng terms, 9 small Gaussians each), or per input: [gaussian, fnn5] (e, ec)
    error_range_n: 200
    error_rate_range_n_per_s: 1500   # error_range / this = how far ahead the rules extrapolate (~ the loop delay)
    output_gain_pct: 3
    feedback_error_gain_pct_per_n: 0.015
    learning:
      cost: quadratic        # quadratic | quartic
      rate_mode: optimal     # optimal | fixed
      eta_wa: 0.0001
      eta_centre: 0.01
      eta_sigma: 0.01
      eta_wf: 0.001
      eta_w23: 0.01          # fnn5 only: the terms' component weights (0 freezes them)
      step_fraction: 1.0
      max_step_fraction: 1.5
      eps_ebp: 0.01
      eps_sn: 0.0001
      forgetting: 0.995
      initial_covariance: 10
      min_sigma: 0.25
      consequent_limit: 6
  pi:
    tuning: fixed            # fixed: kp, ki below | margins: plant_gain_n_per_pct,
                             # plant_time_constant_s, plant_dead_time_s, gain_margin, phase_margin_deg
    kp_pct_per_n: 0.01
    ki_pct_per_n_s: 0.5
  constant:
    override_pct: 100

supervisor:                  # Heidenhain AFC vocabulary in the comments
  override_min_pct: 40       # FMIN
  override_max_pct: 150      # FMAX
  idle_override_pct: 100     # FIDL (air cut)
  entry_override_pct: 80     # FENT
  entry_time_s: 0.1
  slew_up_pct_per_s: 200
  slew_down_pct_per_s: 10000    # 10 % per ms: a cut reaches the CNC within one PMC scan
  cut_on_force_n: 150
  cut_off_force_n: 75
  cut_debounce_s: 0.004
  overload_force_n: 1500     # OVLD
  overload_release_force_n: 1200
  overload_persist_s: 0.05
  overload_reaction: feed_hold   # feed_hold | cut_only
  breakage_spike_ratio: 2.5
  breakage_collapse_ratio: 0.3
  breakage_collapse_recover_ratio: 0.7
  breakage_min_teeth: 8
  tooth_peak_smoothing: 0.1
  stale_timeout_s: 0.005
  flatline_band_n: 0.05
  flatline_time_s: 0.05
  max_force_rate_n_per_s: 5.0e6
  fault_hold_s: 0.02
  fault_ramp_pct_per_s: 200
  fault_feed_hold_s: 0.5
  fault_recover_s: 0.05
  diverge_cost_limit: 50
  diverge_time_s: 0.2
  diverge_rejects_limit: 20

telemetry:
  lcm_url: "udpm://239.255.76.67:7667?ttl=0"
  status_channel: CNCFNN_STATUS
  event_channel: CNCFNN_EVENT
  model_channel: CNCFNN_MODEL
  status_decimation: 1       # every cycle
  model_period_s: 1.0
  queue_capacity: 8192

state:
  directory: /var/lib/cncfnn # systemd StateDirectory; --state-dir overrides
  model_file: model.txt
  save_period_s: 60

shutdown:                    # SIGTERM / SIGINT
  ramp_pct_per_s: 200
  target_pct: 0
  feed_hold: true

logging:
  level: info                # trace | debug | info | warn | error
