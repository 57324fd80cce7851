# cncfnn simulation scenario (units in the key names; docs/simulation.md)
name: "fig12"
description: "Zhou et al. Fig. 12 (our reading): Ti6Al4V slot, ramp 2.0 -> 3.5 mm over 40 mm, 3.5 mm plateau, 10 mm air gap, 2.5 mm block; F programmed for 750 N at the deepest cut"
seed: 1
time_limit_s: 180
tool:
  type: ball_end
  diameter_mm: 20
  teeth: 2
  helix_deg: 30
  axial_disks: 96
workpiece:
  material: "Ti6Al4V"
  segments:
    - {start_mm: 0, end_mm: 40, axial_depth_start_mm: 2, axial_depth_end_mm: 3.5, radial_depth_mm: 20}
    - {start_mm: 40, end_mm: 55, axial_depth_start_mm: 3.5, axial_depth_end_mm: 3.5, radial_depth_mm: 20}
    - {start_mm: 65, end_mm: 95, axial_depth_start_mm: 2.5, axial_depth_end_mm: 2.5, radial_depth_mm: 20}
cutting:
  spindle_rpm: 1200
  milling_mode: up
  programmed_feed_mm_per_min: 140
  path_start_mm: -15
  path_end_mm: 110
dynamometer:
  sensitivity_x_pc_per_n: -7.5
  sensitivity_y_pc_per_n: -7.5
  sensitivity_z_pc_per_n: -3.7
  range_xy_n: 5000
  range_z_min_n: -5000
  range_z_max_n: 10000
  natural_frequency_hz: 2000
  damping_ratio: 0.05
amplifier:
  scale_xy_n_per_v: 200
  scale_z_n_per_v: 500
  output_limit_v: 10
  lowpass_cutoff_hz: 1000
  noise_n_rms: 2
  drift_pc_per_s: 0.03
adc:
  range: bipolar_10v
  scan_rate_hz: 10000
  channel_x: 0
  channel_y: 1
  channel_z: 2
cnc:
  pmc_scan_ms: 8
  drive_dead_time_ms: 20
  drive_time_constant_ms: 100
  drive_accel_limit_mm_per_s2: 2000
  initial_override_pct: 100
control:
  controller: fnn
  reference_force_n: 750
  loop_period_ms: 1
  controller_period_ms: 8
  conditioning: tooth_peak
  lowpass_cutoff_hz: 10
  min_override_pct: 10
  max_override_pct: 250
  slew_up_pct_per_s: 200
  slew_down_pct_per_s: 10000
  air_override_pct: 100
  entry_override_pct: 80
  entry_time_ms: 100
  cut_detect_force_n: 150
  overload_force_n: 1500
  settle_band_pct: 5
  trace_period_ms: 8
pi:
  kp_pct_per_n: 0.3
  ki_pct_per_n_s: 2.5
  windup_tolerance_pct: 1.5
pi_gpm:
  gain_margin: 3
  phase_margin_deg: 60
  step_override_pct: 20
  step_settle_s: 1.5
  step_record_s: 1.5
constant:
  override_pct: 100
fnn:
  tnorm: min
  membership: gaussian
  error_range_n: 200
  error_rate_range_n_per_s: 1500
  output_gain_pct: 3
  feedback_error_gain_pct_per_n: 0.015
  reference_time_constant_ms: 50
  learning_delay_steps: 4
  override_max_pct: 254
  learning:
    cost: quadratic
    rate_mode: optimal
    eta_wa: 1e-04
    eta_centre: 0.01
    eta_sigma: 0.01
    eta_wf: 0.001
    eta_w23: 0.01
    weight_wa: 0
    weight_centre: 1
    weight_sigma: 1
    weight_wf: 0
    weight_w23: 1
    step_fraction: 0.01
    max_step_fraction: 1.5
    eps_ebp: 0.01
    eps_sn: 1e-04
    back_to_ebp_factor: 4
    resume_sn_factor: 10
    cost_filter: 0.5
    forgetting: 0.995
    initial_covariance: 10
    max_covariance_trace: 1e+05
    min_sigma: 0.25
    min_centre_gap: 0.25
    gain_ratio_min: 0.1
    gain_ratio_max: 10
    consequent_limit: 6
