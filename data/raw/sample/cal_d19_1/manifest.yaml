format: stallscope-run-manifest
format_version: '1.0'
run_id: cal_d19_1
kind: calibration
campaign: sample
rig: config/rigs/mit_three_stage.yaml
run: {run_id: cal_d19_1, kind: calibration, distortion: d19, distortion_magnitude: 1.9, distortion_extent_deg: 120.0, screen_angle_deg: 0.0,
  mean_flow: 0.5, end_flow: null, flow_label: calibration flow 1 of 3, controller: none, excitation_harmonic: -1, excitation_frequency: null,
  excitation_amplitude_deg: null, excitation_direction: none, rotor_speed_rpm: 600.0, screen_step_deg: null, duration_s: 2.0,
  settle_s: 0.0}
conditions: {start_time: '1996-03-04T09:00:00', ambient_pressure_Pa: 101457.0, ambient_temperature_K: 295.14}
files:
- {file: scanivalve_0.txt, instrument: scanivalve, screen_angle_deg: 0.0, step: 1a}
- {file: hotwire_0.h5, instrument: hotwire, screen_angle_deg: -5.0, step: 1b}
- {file: scanivalve_1.txt, instrument: scanivalve, screen_angle_deg: -22.5, step: 1c}
- {file: hotwire_1.h5, instrument: hotwire, screen_angle_deg: -27.5, step: 1d}
- {file: scanivalve_2.txt, instrument: scanivalve, screen_angle_deg: 90.0, step: 2a}
- {file: hotwire_2.h5, instrument: hotwire, screen_angle_deg: 85.0, step: 2b}
- {file: scanivalve_3.txt, instrument: scanivalve, screen_angle_deg: 67.5, step: 2c}
- {file: hotwire_3.h5, instrument: hotwire, screen_angle_deg: 62.5, step: 2d}
- {file: scanivalve_4.txt, instrument: scanivalve, screen_angle_deg: 180.0, step: 3a}
- {file: hotwire_4.h5, instrument: hotwire, screen_angle_deg: 175.0, step: 3b}
- {file: scanivalve_5.txt, instrument: scanivalve, screen_angle_deg: 157.5, step: 3c}
- {file: hotwire_5.h5, instrument: hotwire, screen_angle_deg: 152.5, step: 3d}
- {file: scanivalve_6.txt, instrument: scanivalve, screen_angle_deg: 270.0, step: 4a}
- {file: hotwire_6.h5, instrument: hotwire, screen_angle_deg: 265.0, step: 4b}
- {file: scanivalve_7.txt, instrument: scanivalve, screen_angle_deg: 247.5, step: 4c}
- {file: hotwire_7.h5, instrument: hotwire, screen_angle_deg: 242.5, step: 4d}
