format: stallscope-run-manifest
format_version: '1.0'
run_id: stall_d19
kind: stall
campaign: sample
rig: config/rigs/mit_three_stage.yaml
run: {run_id: stall_d19, kind: stall, distortion: d19, distortion_magnitude: 1.9, distortion_extent_deg: 120.0, screen_angle_deg: 0.0,
  mean_flow: 0.479568, end_flow: 0.463112, flow_label: ramp stall+2.0% to -1.5%, controller: none, excitation_harmonic: -1,
  excitation_frequency: null, excitation_amplitude_deg: null, excitation_direction: none, rotor_speed_rpm: 2400.0, screen_step_deg: null,
  duration_s: 10.0, settle_s: 1.0}
conditions: {start_time: '1996-03-04T12:20:00', ambient_pressure_Pa: 101352.2, ambient_temperature_K: 294.27}
files:
- {file: hotwire.h5, instrument: hotwire, screen_angle_deg: 0.0}
