format: stallscope-run-manifest
format_version: '1.0'
run_id: forced_d19_p7.0_h1_w1.2000
kind: forced
campaign: sample
rig: config/rigs/mit_three_stage.yaml
run: {run_id: forced_d19_p7.0_h1_w1.2000, kind: forced, distortion: d19, distortion_magnitude: 1.9, distortion_extent_deg: 120.0,
  screen_angle_deg: 0.0, mean_flow: 0.503076, end_flow: null, flow_label: stall+7.0%, controller: none, excitation_harmonic: 1,
  excitation_frequency: 1.2, excitation_amplitude_deg: 5.0, excitation_direction: counter, rotor_speed_rpm: 2400.0, screen_step_deg: null,
  duration_s: 6.0, settle_s: 1.0}
conditions: {start_time: '1996-03-04T11:20:00', ambient_pressure_Pa: 101468.8, ambient_temperature_K: 296.31}
files:
- {file: hotwire.h5, instrument: hotwire, screen_angle_deg: 0.0}
- {file: agv.h5, instrument: agv}
