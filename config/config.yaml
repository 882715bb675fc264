# stallscope configuration. Validated against workflow/schemas/*.schema.yaml.
reports_dir: reports
logs_dir: logs

# ---------------------------------------------------------------- model (thesis Chapter 3)
model:
  compressor: config/compressors/mit_three_stage.yaml
  n_steady: 32            # harmonics of the steady flow phi_s
  n_perturbation: 16      # harmonics of the perturbation states
  steady_tolerance: 1.0e-11
  # How magnitudes in inlet dynamic heads are turned into d = dp_t/(rho u_w^2), Eq. 2.2:
  # "operating" uses the operating point's mean flow, a number uses that fixed flow coefficient.
  dynamic_head_reference: operating
  keep_tau_perturbation: false    # Eq. 3.63 drops the perturbation of tau_r(phi) (thesis); true keeps it
  stall_mode_max_harmonic: 3      # a mode counts for stability if its dominant harmonic is <= this
  dominant_zero_band: [0.5, 1.5]  # rotor frequencies; the dominant zero of g11 is sought in this band
  distortions:
    uniform: {magnitude: 0.0, extent_deg: 120.0, center_deg: 180.0, label: "uniform flow"}
    d08:     {magnitude: 0.8, extent_deg: 120.0, center_deg: 180.0, label: "0.8 dynamic head, 120 deg"}
    d19:     {magnitude: 1.9, extent_deg: 120.0, center_deg: 180.0, label: "1.9 dynamic head, 120 deg"}
  figures:
    extent_sweep: {distortion: d19, mean_flow: 0.465, extents_deg: [0, 360], n_points: 73}   # Fig 3.7
    zero_sweep: {mean_flow_range: [0.455, 0.52], n_points: 27}                               # Fig 3.8
    transfer_function: {distortion: d19, mean_flow: 0.500, frequency_range: [0.05, 3.0], n_points: 300}
    pole_zero_offset: -0.01   # Fig 5.1 at phi_stall - 1 %
    # --- keys below: model figure rules (workflow/rules/model.smk)
    characteristics: {flow_range: [0.30, 0.75], n_points: 226}                                  # Fig 3.2
    eigenvalue_map: {distortion: d19, radius: 1.5, max_mode_number: 3}                          # Figs 3.3/4.9
    mode_shapes: {fig_3_4: d19, fig_3_5: d08, fig_3_6: uniform}                                  # Figs 3.4-3.6
    mode_shape_modes: [0, 1, 2, 3]
    mode_shape_harmonics: 6          # bars p, 0..6
    zero_sweep_distortions: [uniform, d08, d19]                                                 # Fig 3.8
    travelling_wave: {distortion: d19, mode: 1, n_snapshots: 5, station: measurement}            # Figs 4.10/4.11
    pole_zero: {distortion: d19, harmonics: [0, 1, 2, 3], radii: [2.0, 3.0], plot_radius: 3.5}   # Fig 5.1
    speed_lines:                                                                                 # Figs 4.7/4.8
      figures: {fig_4_7: d08, fig_4_8: d19}
      reference: uniform
      mean_flow_range: [0.40, 0.62]
      n_points: 45
  thesis_reference: config/thesis_reference.yaml
