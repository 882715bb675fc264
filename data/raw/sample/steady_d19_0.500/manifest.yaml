format: stallscope-run-manifest
format_version: '1.0'
run_id: steady_d19_0.500
kind: steady
campaign: sample
rig: config/rigs/mit_three_stage.yaml
run: {run_id: steady_d19_0.500, kind: steady, distortion: d19, distortion_magnitude: 1.9, distortion_extent_deg: 120.0, screen_angle_deg: 0.0,
  mean_flow: 0.5, end_flow: null, flow_label: speed line, controller: none, excitation_harmonic: -1, excitation_frequency: null,
  excitation_amplitude_deg: null, excitation_direction: none, rotor_speed_rpm: 2400.0, screen_step_deg: null, duration_s: 1.0,
  settle_s: 0.0}
conditions: {start_time: '1996-03-04T10:00:00', ambient_pressure_Pa: 101276.4, ambient_temperature_K: 297.16}
files:
- {file: scanivalve.txt, instrument: scanivalve, screen_angle_deg: 0.0}
- {file: hotwire.h5, instrument: hotwire, screen_angle_deg: 0.0}
