# stallscope configuration. Validated against workflow/schemas/*.schema.yaml.
reports_dir: reports
data_dir: data    # intermediates <data_dir>/<stage>/ (files a later rule reads); reports_dir is a sink, read by no rule
logs_dir: logs

# ---------------------------------------------------------------- the campaign to process (one line to switch)
# simulated: written by the rig simulator (workflow rule simulate_run) into <simulated_dir>/<name>/{raw,truth}
#            from the committed run sheet <simulation.campaigns_dir>/<name>.tsv (programmes: thesis, ci)
# recorded:  a lab's own logs — <path>/runs.tsv and one folder per run (docs/raw-formats.md); read, never
#            written: the workflow refuses to start if any output could land inside <path>
campaign: {kind: simulated, name: thesis}
# campaign: {kind: recorded, path: data/raw/sample}     # the worked example (README, "Process your own rig's logs")
simulated_dir: data/simulated
# runs processed together in one job (a job's fixed cost ~1-3 s is paid per batch, not per run): a batch =
# consecutive runs of one operating-point set (forced) or one kind, up to this much record / runs; the simulator's
# batches group runs by kind only, with their own budget (its jobs start slower; touching a raw file re-runs only
# its processing batch, so the processing batches stay small)
workflow: {batch_record_s: 600.0, batch_max_runs: 64, simulate_batch_record_s: 1200.0, simulate_batch_max_runs: 128}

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
    convergence: {distortion: d19, mean_flow: 0.47, ladder: [[8, 4], [12, 6], [16, 8], [24, 12], [32, 16], [48, 24]]}   # section 3.3.3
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

# ---------------------------------------------------------------- rig simulator (thesis Chapter 2; analysis.rig)
simulation:
  campaigns_dir: config/campaigns  # committed run sheets <campaign>.tsv (`stallscope simulate plan`)
  rig: config/rigs/mit_three_stage.yaml
  sim_rate_hz: 1000.0              # simulation rate (integer multiple of the 500 Hz DAQ rate)
  preroll_s: 2.0                   # simulated before the record (noise stationary, filters settled)
  campaign_seed: 1996              # hot-wire King's-law coefficients of the campaign
  campaign_start: "1996-03-04T09:00:00"
  n_steady: 32
  n_perturbation: 16
  process_noise: {p_t1_rms: 0.004, harmonic_decay: 0.5, p_s6_rms: 0.004, f_min_rotor: 0.01}   # 1/f spectra (§4.3)
  measurement_noise: {white_rms: 0.003, one_over_f_rms: 0.003, f_min_rotor: 0.01, electronic_V: 0.0003}
  once_per_rev: {uniform: [0.0003, 0.0015, 0.0001, 0.0001], per_dynamic_head: [0.001, 0.001, 0.002, 0.0008]}
  modulation: {epsilon: 0.5}       # rotor-locked modulation -> sidebands at omega_r +- omega_1 (§4.2.2)
  temperature: {mean_K: 295.15, spread_K: 2.0, drift_K_per_hour: 0.5}
  calibration: {speeds_rpm: [600.0, 1500.0, 2400.0], flows: [0.50, 0.60, 0.78], record_s: 2.0, turbulence_rms: 0.004}
  stall_model: {phi_branch: 0.30, phi_valley: 0.10, psi_valley: 0.35, reverse_curvature: 5.0, grid_step: 0.0005,
                detect_drop: 0.08, post_stall_s: 2.0}
  # Eq. 5.10's second-order term of psi (1/2 psi'' dphi^2; the stall runs' characteristic) in the dynamics of the
  # open-loop forced runs of these campaigns (§5.4). Near stall it bounds what a forced run may excite: a face-flow
  # perturbation beyond the critical amplitude (~0.03 at phi_stall + 1 %) stalls the run, hence max_response below.
  # Off by default: with it on, the thesis programme's open-loop run forced_d19_p7.0_h1_w0.6000_co (1.9 dyn. heads,
  # +7 %, 5 deg co-rotating at 0.6 omega_r) stalls (face flow -0.30 during the settle), so the d19 sets need
  # max_response caps before the default campaign can use it. Fig. 5.6's finding does not depend on it (issue 14).
  forced_second_order: []
  # "true" compressors for parameter identification (analysis.rig.variants): appE is near the thesis's
  # identified values (App. E table): geometry directly; the characteristic turned about phi = 0.47 so that
  # d psi/d phi = -0.115 there, d psi/d gamma x 0.63, psi lowered by 0.3 (k_t = 2 psi/phi^2 = 6.4)
  rig_variants:
    appE: {mu_r: 0.58, mu_s: 0.68, mu_a: 0.15, x_m: -0.47, reaction: 0.76, tau_f: 1.53,
           psi_slope_change: -0.08, pivot_flow: 0.47, dpsi_dgamma_scale: 0.63, psi_offset: -0.3}
  programmes:                      # the thesis programme at two sizes (analysis.rig.campaign.plan_campaign)
    thesis:
      calibration: {distortions: [uniform, d08, d19]}
      steady: {distortions: [uniform, d08, d19], speed_line_flows: [0.47, 0.49, 0.51, 0.54, 0.57, 0.60, 0.63, 0.66],
               record_s: 2.0, profiles: {distortions: [d08, d19], mean_flow: 0.50, screen_step_deg: 15.0}}
      noise: {distortions: [uniform, d08, d19], offsets_pct: [1.0, 3.0, 7.0, 17.0], duration_s: 60.0}
      forced:
        settle_s: 5.0
        duration_s: 10.0
        frequencies: [0.1, 0.2, 0.3, 0.35, 0.4, 0.45, 0.6, 0.8, 1.2, 1.5, 2.5, 3.0]
        # directions: the thesis excited counter-rotating waves only (App. C.2, rig linearity); the simulator is
        # linear, and the co-rotating runs give g_pq at positive frequencies, where the first mode is (sysid)
        sets:
          - {distortions: [d19], offsets_pct: [17.0, 7.0], controller: none, harmonics: [0, 1, 2, 3], directions: [counter, co]}
          - {distortions: [d19], offsets_pct: [-0.4], controller: DF, harmonics: [0, 1, 2, 3]}
          - {distortions: [uniform, d08], offsets_pct: [17.0], controller: none, harmonics: [1], directions: [counter, co]}
          # App. E: uniform flow at phi = 0.470, all harmonics both ways, on the "true" compressor appE; 2 deg co-rotating
          # at the first mode would stall it with the second-order term: responses capped (max_response: face flow coefficient)
          - {distortions: [uniform], mean_flows: [0.470], controller: none, harmonics: [0, 1, 2, 3], directions: [counter, co],
             rig_variant: appE, max_response: 0.008}
          # Fig. 5.6 (§5.4): the full uniform-flow G near the model's uniform stall point (+1 %; the thesis's 0.460 is its
          # measured stall point) and at phi = 0.470, all harmonics both ways, responses capped as above (0.005 near stall)
          - {distortions: [uniform], offsets_pct: [1.0], controller: none, harmonics: [0, 1, 2, 3], directions: [counter, co],
             max_response: 0.005}
          - {distortions: [uniform], mean_flows: [0.470], controller: none, harmonics: [0, 1, 2, 3], directions: [counter, co],
             max_response: 0.008}
          # ... and amplitude variants x0.5 and x2 (opsets "<flow label> x0.5", "... x2") of harmonics 0 and 1: does the coupling
          # grow with the perturbation? (caps halved before scaling: x2 reaches the main sets' cap)
          - {distortions: [uniform], offsets_pct: [1.0], controller: none, harmonics: [0, 1], directions: [counter, co],
             frequencies: [0.2, 0.35, 0.8, 1.5], max_response: 0.0025, amplitude_scales: [0.5, 2.0]}
          - {distortions: [uniform], mean_flows: [0.470], controller: none, harmonics: [0, 1], directions: [counter, co],
             frequencies: [0.2, 0.35, 0.8, 1.5], max_response: 0.004, amplitude_scales: [0.5, 2.0]}
        # closed-loop reference sets: 7 runs per frequency (h0; h1..h3 counter and co), MIMO G = G2 G1^-1 (App. C.2)
        reference_sets:
          - {distortions: [d19], offsets_pct: [-0.4], controller: DF, frequencies: [0.35, 0.4, 0.45, 0.6]}
      closed_loop: {distortions: [d08, d19], controllers: [HF, HFC, DF], offset_pct: -0.4, duration_s: 60.0}
      stall: {distortions: [uniform, d08, d19], start_offset_pct: 2.0, end_offset_pct: -1.5, settle_s: 5.0, ramp_s: 60.0}
      # closed-loop stall inception (Table 5.2, "simulated rig"; §2.4.2): throttle closed slowly with each controller,
      # from +1 % to -10 % of the open-loop model stall point in 120 s (HF's model stall point is 7 % below it)
      closed_loop_stall:
        start_offset_pct: 1.0
        end_offset_pct: -10.0
        settle_s: 5.0
        ramp_s: 120.0
        sets:
          - {distortions: [d19, d08], controllers: [LQG, HF, DF]}
          - {distortions: [d08], controllers: [HFC, HF-8, DF-8]}
    ci:
      calibration: {distortions: [d19]}
      steady: {distortions: [d19], speed_line_flows: [0.50, 0.60], record_s: 1.0,
               profiles: {distortions: [d19], mean_flow: 0.50, screen_step_deg: 90.0}}
      noise: {distortions: [uniform, d19], offsets_pct: [1.0], duration_s: 40.0}
      forced:
        settle_s: 2.0
        duration_s: 10.0
        frequencies: [0.4, 1.2]
        sets:
          - {distortions: [d19], offsets_pct: [7.0], controller: none, harmonics: [1], directions: [counter, co],
             frequencies: [0.2, 0.3, 0.4, 0.6, 1.2]}
          - {distortions: [d19], offsets_pct: [-0.4], controller: DF, harmonics: [1], frequencies: [0.4]}
          - {distortions: [uniform], mean_flows: [0.470], controller: none, harmonics: [0, 1, 2, 3], directions: [counter, co],
             rig_variant: appE, frequencies: [0.2, 0.4, 0.8, 1.5]}
          # Fig. 5.6 in miniature (6 runs): uniform flow at phi_stall + 1 % and 0.470, harmonics 0 and 1, one frequency
          - {distortions: [uniform], offsets_pct: [1.0], controller: none, harmonics: [0, 1], directions: [counter, co],
             frequencies: [0.35], max_response: 0.005}
          - {distortions: [uniform], mean_flows: [0.470], controller: none, harmonics: [0, 1], directions: [counter, co],
             frequencies: [0.35], max_response: 0.008}
        reference_sets:
          - {distortions: [d19], offsets_pct: [-0.4], controller: DF, frequencies: [0.4]}
      closed_loop: {distortions: [d19], controllers: [DF], offset_pct: -0.4, duration_s: 10.0}
      stall: {distortions: [d19], start_offset_pct: 2.0, end_offset_pct: -1.5, settle_s: 2.0, ramp_s: 20.0}
      closed_loop_stall: {start_offset_pct: 1.0, end_offset_pct: -6.0, settle_s: 2.0, ramp_s: 30.0,
                          sets: [{distortions: [d19], controllers: [DF]}]}     # one closed-loop stall run
    # the worked example of a *recorded* campaign, written once into data/raw/sample/ (committed; only read since):
    #   stallscope simulate plan --campaign sample --out data/raw/sample/runs.tsv
    #   stallscope simulate campaign --campaign sample --raw-dir data/raw/sample --truth-dir <scratch>
    sample:
      calibration: {distortions: [d19]}
      steady: {distortions: [d19], speed_line_flows: [0.50, 0.60], record_s: 1.0}
      noise: {distortions: [d19], offsets_pct: [7.0], duration_s: 20.0}
      forced:
        settle_s: 1.0
        duration_s: 6.0
        frequencies: [0.4, 1.2]
        sets:
          - {distortions: [d19], offsets_pct: [7.0], controller: none, harmonics: [1], directions: [counter, co]}
      stall: {distortions: [d19], start_offset_pct: 2.0, end_offset_pct: -1.5, settle_s: 1.0, ramp_s: 10.0}

# ---------------------------------------------------------------- measurement processing (thesis Ch. 4, §5.3, App. C)
processing:
  interim_dir: data/interim       # <campaign>/<run>.h5: physical units, clocks aligned
  processed_dir: data/processed   # <campaign>/{calibration.json, runs/, spectra/, frd/<opset>.npz}
  compressor: config/compressors/mit_three_stage.yaml
  rig: config/rigs/mit_three_stage.yaml   # instrument positions, hot-wire overheat, AGV sectors (not truth)
  main_distortion: d19
  n_harmonics: 3
  agv_sectors: true               # AGV harmonics of the piecewise-constant 30 deg sectors (not a continuum)
  calibration: {max_rel_error: 0.05, max_out_of_range: 0.2, temperature_correction: true}
  on_unusable_run: flag           # flag (write a marked-unusable product, report it) or fail
  # sense checks of the hot-wire and AGV logs (analysis.rigdata.plausibility; docs/raw-formats.md "Plausibility
  # checks"): an error where a file cannot be right, a flag with the number where it is suspicious. Defaults and
  # units: workflow/schemas/processing.schema.yaml. Ambient-temperature / screen-angle ranges: processing.consistency.
  plausibility:
    angle_tolerance_deg: 0.5            # sensor / vane angles vs the rig description
    hotwire_trigger_tolerance_s: 1.0e-3 # hot-wire trigger vs the first sample of the record
    agv_trigger_tolerance_ticks: 1.0    # AGV trigger latch vs the clock mapping from the command steps
    agv_trigger_grid_tolerance_ticks: 0.01
    clock_step_tolerance_ticks: 0.75    # command steps off the DAQ grid -> a controller reset (error)
    clock_drift_margin_ppm: 10.0        # beyond the rig's documented drift range -> flag
    clock_offset_margin_s: 0.01
    agv_log_margin_s: 0.05              # AGV log from 50 ms before to 50 ms after the hot-wire record
    agv_margin_tolerance_s: 3.0e-3
    encoder_slew_factor: 1.0            # encoder step limit: factor x 2 limit omega_n / rate
    deflection_margin_deg: 2.0
    rail_flag_fraction: 1.0e-3          # per channel, fraction of samples at an ADC rail -> flag
    rail_unusable_fraction: 0.5         # ... -> the channel is excluded (saturated)
    dead_min_std_counts: 0.5            # dead-wire rule (issue 15): ADC counts, not volts
    dead_max_distinct_counts: 2
    dead_relative_std: 0.05             # vs the median std of the other wires of the record
    dead_min_mean_V: 0.05
    duration_flag_rtol: 0.01            # record length vs the run sheet's duration_s
    duration_error_rtol: 0.5
  consistency:                    # validate_run (analysis.rigdata.consistency; docs/raw-formats.md): error outside, flag if noted
    flow_coefficient_range: [0.2, 1.0]         # Pitot-mean and orifice flow coefficient U/u_w, u_w = 2 pi r N (-)
    pitot_orifice_max_rel_diff: 0.3            # |phi_Pitot / phi_orifice - 1| (-; 0.07 in the d19 simulated scans)
    sheet_flow_max_rel_diff: 0.1               # flag: |phi_orifice / run-sheet mean_flow - 1| (-)
    ambient_pressure_Pa: [50000.0, 110000.0]   # Scanivalve header and manifest conditions (Pa)
    ambient_temperature_K: [200.0, 350.0]      # (K)
    max_abs_screen_angle_deg: 720.0            # screen angle in Scanivalve headers and manifest entries (deg)
    screen_angle_tolerance_deg: 0.01           # manifest entry vs the file's own screen angle (deg)
    sheet_rtol: 1.0e-5                         # manifest run: numbers vs the run sheet, relative (-)
  spectra: {nperseg: 1024, stall_limit: 0.15, prestall_revs: 2400}
  transfer: {settle_s: 0.0, mode: trim, freq_rtol: 0.002, anti_alias: {order: 4, cutoff_hz: 200.0}}
  # phase speeds before stall (Fig. 4.14) by least squares over phase_window_tau. The thesis fitted
  # -15 < tau < -5 (1.6 rev); on simulated stall runs that window scatters by +-0.05 omega_r against the
  # model's first mode, -100 < tau < -5 (15 rev) by <= 0.013 (uniform, 0.8, 1.9 dyn. heads and ci).
  stall: {limit: 0.15, hold_revs: 20, phase_window_tau: [-100.0, -5.0]}
  figures: {model_points: 161}

# ---------------------------------------------------------------- system identification (thesis App. D, E)
sysid:
  # Until a full measured campaign exists the stage identifies model-generated transfer functions with
  # synthetic complex Gaussian noise, std = noise_rel |g| + noise_floor max|g| (stated in every product).
  synthetic:
    harmonics: [0, 1, 2, 3]
    frequency_range: [0.05, 3.0]     # |omega| in rotor frequencies, log-spaced, both signs
    n_frequencies: 60                # per sign
    noise_rel: 0.01
    noise_floor: 1.0e-4
    seed: 1996
    points:                          # operating points (model section distortions)
      d19_0.480: {distortion: d19, mean_flow: 0.480}
      d19_0.500: {distortion: d19, mean_flow: 0.500}
      d19_0.520: {distortion: d19, mean_flow: 0.520}
      d19_0.550: {distortion: d19, mean_flow: 0.550}
  fit:
    orders: [1, 12]                  # candidate orders (inclusive range) for order selection
    pole_tolerance: 0.02             # |identified - model| of the dominant g_11 pole, rotor frequencies
  figure_4_22: {point: d19_0.500, radius: 3.0}
  bases: {max_degree: 8, orders: [2, 4, 6, 8, 10, 12, 14, 16], decades: 3.0, seed: 7}
  paramid:
    mean_flow: 0.47
    harmonics: [0, 1, 2, 3]
    frequency_range: [0.05, 3.0]
    n_frequencies: 30                # per sign
    noise_rel: 0.03
    seed: 1996
    confidence: 0.95
    # the campaign's uniform-flow set at phi = 0.470 simulated on the "true" compressor appE
    # (simulation.rig_variants) -> table_E_1 / fig_E_1; the same compressor generates the model data of
    # table_E_1_model / fig_E_1_model (n_frequencies, noise_rel, seed above)
    rig_variant: appE
    opset: uniform_phi0.470_none_appE
  measured: {}                       # name: FRD file (docs/frd-format.md) to fit, e.g. processing outputs
  fit_processing_frds: true          # fit every FRD of the processing stage (table_sysid_campaign_g11)

# ---------------------------------------------------------------- active control (thesis Chapter 5; analysis.control)
control:
  # Table 5.1 lives in the rig file (control.controllers, shared with the simulator), with the loop's facts:
  # DAQ/control rate, computation delay, AGV servos, anti-alias filters, hot-wire and vane angles.
  rig: config/rigs/mit_three_stage.yaml
  max_harmonic: 3                    # harmonics 0..3 sensed and commanded
  extra_controllers:                 # the errata's variants of Table 5.1 (thesis-errata.md, Chapter 5)
    HFC_k21_135: {base: HFC, b21: 135.0, description: "HFC with k21 = 2 e^{i135 deg} (section 5.3.2 text)"}
    DF_b33_90: {base: DF, b33: 90.0, description: "DF with beta33 = 3 beta = 90 deg (Eq. 5.1, section 5.3.4)"}
  layouts:
    upstream_16: {sensors: rig, actuators: rig, station: measurement, label: "16 hot-wires at x_m, 12 AGVs"}
    upstream_8: {sensors: {count: 8, first_angle_deg: 0.0, spacing_deg: 45.0}, actuators: rig, station: measurement,
                 label: "8 hot-wires at x_m (every other wire), 12 AGVs"}
    rotor1_8: {sensors: {count: 8, first_angle_deg: 0.0, spacing_deg: 45.0}, actuators: rig, station: rotor1,
               label: "8 hot-wires behind rotor 1 (same angles), 12 AGVs"}
  search: {flow_range: [0.40, 0.52], step: 0.01, xtol: 1.0e-5}   # closed-loop stall search (as the open-loop one)
  table_5_2:
    reference: uniform               # percentages relative to the uniform-flow open-loop stall point (thesis)
    distortions: [d19, d08]
    rows:
      - {label: No control, controller: none}
      - {label: LQG, controller: LQG}
      - {label: HF, controller: HF}
      - {label: HFC, controller: HFC, distortions: [d08]}
      - {label: DF, controller: DF}
      - {label: HF-8, controller: HF, layout: upstream_8, distortions: [d08], rig_controller: HF-8}
      - {label: DF-8, controller: DF, layout: upstream_8, distortions: [d08], rig_controller: DF-8}
      - {label: DF-8 behind rotor 1, controller: DF, layout: rotor1_8, distortions: [d08], thesis_key: DF-8}
      - {label: "HFC, k21 at 135 deg", controller: HFC_k21_135, distortions: [d08], thesis_key: HFC}
      - {label: "DF, beta33 = 90 deg", controller: DF_b33_90, thesis_key: DF}
  # Fig. 5.5: at the operating point of the closed-loop runs (simulation.programmes.*.closed_loop: 0.4 % below
  # the open-loop stall point), main distortion (1.9 dynamic heads). The thesis does not say; our choice.
  root_locus: {distortion: d19, offset_pct: -0.4, controllers: [HF, DF], layout: upstream_16, n_gains: 51,
               window: [[-1.2, 0.1], [0.0, 1.6]]}
  # Fig. 5.2: stall point vs the sensor/actuator offset (Eqs. 5.7-5.8). LQG and HFC use the coupling; HF, DF do not.
  offset_sweep: {distortion: d08, controllers: [LQG, HFC, HF, DF], layout: upstream_16, offsets_deg: [-90.0, 90.0],
                 n_points: 19}
  # LQG (section 5.2.1): its design lives in the rig file (control.lqg), shared with the rig simulator like Table 5.1
  # section 5.4.1 (a): critical initial amplitude with the second-order term of psi (Eq. 5.10), phi_stall + 1 %
  critical_amplitude: {distortion: d08, offset_pct: 1.0, characteristics: [psi, psi_i], rtol: 0.02, t_end: 300.0}
  # section 5.4.1 (b): saturated loop (each vane clipped), from the least-stable mode at a given peak |dphi|
  vane_limit: {distortions: [d08], controllers: [DF, HF], limits_deg: [15.0, 12.0, 6.0, 3.0], initial_amplitudes: [0.03, 0.1],
               n_samples: 600}
  thesis_reference: config/thesis_reference_ch5.yaml
