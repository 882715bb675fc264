# MIT three-stage low-speed compressor rig: instruments and their positions (thesis §2.1-2.3, Fig. 2.4,
# Tables 2.1-2.2). Used by the rig simulator (analysis.rig) and by the report (Fig. 2.4, Tables 2.1-2.2).
# Angles are circumferential positions in degrees, positive in the direction of rotor rotation.
# The sensor layout of Fig. 2.4 is not legible in the text; where the thesis gives no number the value
# below is our choice (marked "choice").
name: MIT three-stage compressor rig
compressor: config/compressors/mit_three_stage.yaml
nominal:
  rotor_speed_rpm: 2400.0
  wheel_speed_m_s: 72.0
  mean_radius_m: 0.286
  ambient_pressure_Pa: 101325.0
  ambient_temperature_K: 295.15
  gas_constant_J_kgK: 287.05
hotwires:
  count: 16
  first_angle_deg: 0.0            # choice; 22.5 deg spacing (thesis)
  spacing_deg: 22.5
  axial_station: -0.6             # x_m, mean radii upstream of the compressor face (Table 3.2)
  probe: Dantec 55-P11, 56C17 bridges, CTA 56C01
  wire_temperature_K: 523.15      # overheat (choice)
  reference_temperature_K: 293.15 # temperature at which the King's-law coefficients hold (choice)
  kings_law:                      # E^2 = A + B U^n per wire, drawn once per campaign (choice)
    A_V2: {mean: 1.40, std: 0.05}
    B: {mean: 0.85, std: 0.04}
    n: {low: 0.40, high: 0.45}
  calibration_range_m_s: [6.0, 60.0]
  anti_alias: {type: bessel, order: 4, cutoff_hz: 200.0}
  sample_rate_hz: 500.0
  adc: {bits: 16, range_V: [0.0, 5.0], model: Analogic HS DAS-16 + AMUX-64-X}
pitot_probes:                     # total-static probes, midspan, upstream of the AGVs
  count: 8
  offset_from_hotwire_deg: 5.0    # 5 deg from every other hot-wire (thesis)
  hotwire_stride: 2
screen_pitot_probes:              # behind the distortion screen (thesis: 2 probes; angles are a choice)
  angles_deg: [0.0, 180.0]
static_taps:                      # outer casing (thesis: 8 upstream, 8 downstream); angles are a choice
  upstream: {count: 8, first_angle_deg: 11.25, spacing_deg: 45.0, axial_station: -0.6}
  downstream: {count: 8, first_angle_deg: 11.25, spacing_deg: 45.0}
scanivalve:
  channels: 48
  unit: inH2O                     # engineering unit configured in the scanner software (choice)
  samples_averaged: 64
  transducer_noise_Pa: 0.5
orifice:
  baratron_noise_fraction: 0.0008 # standard deviation of the flow measurement < 0.08 % (thesis)
  discharge_constant: 1.0         # flow = discharge_constant * sqrt(dp / dp_ref) * ... (see analysis.rig.instruments)
rotor_pickup:
  teeth: 60
  volts_per_hz: 0.001             # frequency-to-voltage converter (choice)
  speed_jitter_fraction: 0.0005
agvs:
  count: 12
  first_angle_deg: 15.0           # choice; 30 deg spacing
  spacing_deg: 30.0
  controller: DMC 430 servo motion controller
  controller_rate_hz: 2000.0
  encoder_counts_per_rev: 4096
  servo_bandwidth_rotor_freq: 2.0 # closed-loop servo bandwidth, rotor frequencies (thesis: ~2 omega_r)
  servo_damping: 0.7
  bandwidth_mismatch: 0.03        # amplifiers matched to better than 3 % (thesis)
  deflection_limit_deg: 15.0
  clock_offset_s: {low: -0.5, high: 0.5}
  clock_drift_ppm: {low: -80.0, high: 80.0}
control:
  rate_hz: 500.0                  # main control loop = DAQ rate
  computational_delay_samples: 1
  # Table 5.1 (gains k, spatial phases beta in deg); k00 for the zeroth harmonic. HFC's k21 uses the table's
  # 45 deg (the text of §5.3.2 quotes 2 e^{i 135 deg} as the best value). DF's third harmonic: table 120 deg.
  controllers:
    HF:  {k00: 0.0, k11: 5.0, b11: 36.0, k22: 4.1, b22: 91.0, k33: 2.1, b33: 110.0}
    HFC: {k00: 0.0, k11: 5.0, b11: 36.0, k21: 2.0, b21: 45.0, k22: 4.1, b22: 91.0, k33: 2.1, b33: 110.0}
    DF:  {k00: 3.0, k11: 3.0, b11: 30.0, k22: 3.0, b22: 60.0, k33: 3.0, b33: 120.0}
  gain_scale: 1.0                 # K in (AGV radians)/(flow coefficient measured at x_m) = Table 5.1 value x gain_scale
  # LQG (section 5.2.1; analysis.control.lqg), designed on the 16 hot-wires and 12 AGVs for each distortion label
  # (config model.distortions) of `targets`: basic model with the slope left of the peak reduced until its stall
  # point is the target (the thesis: the measured open-loop stall point), designed at target + design_offset_pct;
  # modes inside `radius` omega_r; LQR weights Q = output_weight C^T C + state_weight I, R = input_weight I;
  # Kalman: process noise I, measurement c I with c giving kalman_bandwidth (omega_r); controller reduced to
  # <= controller_states states. Used by the control stage (Table 5.2, Fig. 5.2) and the simulator (controller LQG).
  lqg: {targets: {d19: 0.480, d08: 0.462}, design_offset_pct: -1.0, radius: 3.0, match_to: 2.0, output_weight: 1.0,
        state_weight: 1.0e-3, input_weight: 1.0, kalman_bandwidth: 1.5, controller_states: 10, pade_order: 1}
tables:
  table_2_1:
    title: MIT Three-Stage Axial Compressor Design Parameters
    rows:
      - [Tip Diameter (mm), 610.0]
      - [Hub-to-Tip Ratio, 0.88]
      - [Design Average Reaction, 0.75]
      - [Design Flow Coefficient, 0.59]
      - [Pressure Rise Coefficient (design), 2.03]
      - [Efficiency (design), "84.3%"]
      - [Stalling Flow Coefficient, 0.460]
  table_2_2:
    title: MIT Three-Stage Axial Compressor Parameters
    columns: [Row, No. of Blades, Chord or axial gap (mm), Camber (deg), Stagger (deg), Tip Clearance (mm), Leading Edge Blade Angle (deg), Trailing Edge Blade Angle (deg)]
    rows:
      - [IGV, 125, 20.1, 11.0, 8.1, null, 0.0, 10.0]
      - [IGV-AGV Gap, null, 6.0, null, null, null, null, null]
      - [AGVs, 12, 81.2, 0.0, 8.1, null, 8.1, 8.1]
      - [AGV-R1 Gap, null, 13.0, null, null, null, null, null]
      - [Rotor 1, 54, 45.2, 17.0, 42.8, 0.97, 50.0, 41.0]
      - [R1-S1 Gap, null, 20.0, null, null, null, null, null]
      - [Stator 1, 85, 31.4, 27.0, 11.0, 0.81, 18.0, -1.0]
      - [S1-R2 Gap, null, 20.0, null, null, null, null, null]
      - [Rotor 2, 55, 44.8, 18.0, 43.5, 0.94, 54.5, 36.5]
      - [R2-S2 Gap, null, 20.0, null, null, null, null, null]
      - [Stator 2, 88, 31.3, 25.0, 12.0, 0.94, 27.5, 2.5]
      - [S2-R3 Gap, null, 20.0, null, null, null, null, null]
      - [Rotor 3, 49, 50.7, 20.0, 44.6, 0.89, 58.0, 38.0]
      - [R3-S3 Gap, null, 18.0, null, null, null, null, null]
      - [Stator 3, 90, 31.4, 53.0, 5.5, 0.86, 36.5, -17.0]
