$schema: "https://json-schema.org/draft/2020-12/schema"
description: Section `processing` of the stallscope config (measurement processing, thesis Chapter 4, §5.3, App. C).
type: object
properties:
  interim_dir: {type: string, default: data/interim, description: "<interim_dir>/<campaign>/<run>.h5"}
  processed_dir: {type: string, default: data/processed, description: "<processed_dir>/<campaign>/{calibration.json, runs/, spectra/, frd/}"}
  compressor: {type: string, default: config/compressors/mit_three_stage.yaml, description: "the compressor description (analysis.model.compressor) the model overlays use; relative to the workflow folder"}
  rig: {type: string, default: config/rigs/mit_three_stage.yaml, description: "the rig description (analysis.rigdata.description): instrument angles, hot-wire overheat, AGV sectors; relative to the workflow folder"}
  main_distortion: {type: string, default: d19, description: "the distortion of the figures' main runs (analysis.processing.campaign.figure_selection)"}
  n_harmonics: {type: integer, minimum: 1, maximum: 7, default: 3, description: "highest spatial harmonic n of the decomposition of the flow coefficient and the AGV deflection"}
  agv_sectors: {type: boolean, default: true, description: "AGV harmonics of the piecewise-constant vane sectors (rig agvs.spacing_deg), not of a continuum"}
  nominal_wheel_speed_m_s: {type: number, exclusiveMinimum: 0, default: 72.0, description: "wheel speed u_w (m/s) that makes the steady profiles dimensionless (a scan without hot-wire records has no measured rotor speed)"}
  calibration:
    type: object
    default: {}
    properties:
      max_rel_error: {type: number, exclusiveMinimum: 0, default: 0.05, description: "largest relative error (dimensionless) of the King's-law fit"}
      max_out_of_range: {type: number, minimum: 0, maximum: 1, default: 0.2, description: "largest fraction (dimensionless) of a wire's samples outside its calibrated velocity range before the wire is excluded"}
      temperature_correction: {type: boolean, default: true, description: "correct the hot-wire voltages for the ambient temperature (rig hotwire block)"}
    additionalProperties: false
  on_unusable_run: {type: string, enum: [flag, fail], default: flag, description: "a run whose product is unusable: flag (write it marked unusable, report it) or fail the job"}
  plausibility:
    description: >-
      Thresholds of the sense checks of the hot-wire and AGV logs (analysis.rigdata.plausibility; the rules with
      their numbers in docs/raw-formats.md, "Plausibility checks"). Errors stop the ingest; flags (with the number)
      go into the run's flags and the run report.
    type: object
    properties:
      angle_tolerance_deg:
        description: "Largest circular difference (deg) of a logged sensor/vane angle from the rig description; above: error."
        default: 0.5
        type: number
        exclusiveMinimum: 0
      hotwire_trigger_tolerance_s:
        description: "Largest |hot-wire trigger time - first sample time| (s); the trigger is the first sample. Above: error."
        default: 0.001
        type: number
        minimum: 0
      agv_trigger_tolerance_ticks:
        description: "Allowed distance (controller ticks of 1/rate, 0.5 ms at 2 kHz) of the AGV trigger latch outside [0, 1] tick after the DAQ trigger on the clock mapping from the command steps (plus 3 timing STDs). Above: error."
        default: 1.0
        type: number
        minimum: 0
      agv_trigger_grid_tolerance_ticks:
        description: "Largest distance (controller ticks) of the latched AGV trigger from the log's sample grid; above: error."
        default: 0.01
        type: number
        minimum: 0
      clock_step_tolerance_ticks:
        description: "Largest distance (controller ticks) of a command step from a DAQ tick on the aligned clock (the step time minus half a tick; a consistent clock keeps it within 0.5 tick); above: error (the controller clock jumped, e.g. a reset mid-log)."
        default: 0.75
        type: number
        exclusiveMinimum: 0
      clock_drift_margin_ppm:
        description: "Margin (ppm) beyond the rig's documented agvs.clock_drift_ppm range (plus one controller tick over the log) before the fitted drift is flagged."
        default: 10.0
        type: number
        minimum: 0
      clock_offset_margin_s:
        description: "Margin (s) beyond the rig's documented agvs.clock_offset_s range before the fitted offset is flagged."
        default: 0.01
        type: number
        minimum: 0
      agv_log_margin_s:
        description: "Documented lead and trail (s) of the AGV log around the hot-wire record; null disables the check."
        default: 0.05
        type: [number, "null"]
        minimum: 0
      agv_margin_tolerance_s:
        description: "Tolerance (s, plus one controller tick) of the lead/trail on the aligned clock; outside: flag (AGV trigger or mapping off by whole DAQ ticks)."
        default: 0.003
        type: number
        exclusiveMinimum: 0
      encoder_slew_factor:
        description: "Encoder step limit per sample as a multiple (dimensionless) of 2 x deflection limit x omega_n / rate (servo bandwidth from the rig description); above: error."
        default: 1.0
        type: number
        exclusiveMinimum: 0
      deflection_margin_deg:
        description: "Allowed |deflection| (deg) beyond the rig's deflection limit (servo overshoot); above: error."
        default: 2.0
        type: number
        minimum: 0
      rail_flag_fraction:
        description: "Fraction (dimensionless) of a channel's samples at an ADC rail (0 or 2^adc_bits - 1) above which it is flagged as saturated."
        default: 0.001
        type: number
        minimum: 0
      rail_unusable_fraction:
        description: "Fraction (dimensionless) of samples at a rail above which the channel is excluded (saturated, not dead)."
        default: 0.5
        type: number
        exclusiveMinimum: 0
      dead_min_std_counts:
        description: "A wire whose standard deviation is below this (ADC counts) is dead (nothing the ADC resolves)."
        default: 0.5
        type: number
        minimum: 0
      dead_max_distinct_counts:
        description: "A wire with at most this many distinct ADC values (count) is stuck (dead)."
        default: 2
        type: integer
        minimum: 0
      dead_relative_std:
        description: "A wire whose standard deviation is below this fraction (dimensionless) of the median of the other wires of the record is dead."
        default: 0.05
        type: number
        minimum: 0
      dead_min_mean_V:
        description: "A wire whose mean bridge voltage (V) is below this is dead."
        default: 0.05
        type: number
        minimum: 0
      duration_flag_rtol:
        description: "|record length / run-sheet duration_s - 1| (dimensionless) above which a forced/noise record is flagged."
        default: 0.01
        type: number
        minimum: 0
      duration_error_rtol:
        description: "... above which it is an error."
        default: 0.5
        type: number
        minimum: 0
    additionalProperties: false
  consistency:
    description: Thresholds of the run validation (analysis.rigdata.consistency, docs/raw-formats.md).
    type: object
    properties:
      flow_coefficient_range:
        description: Plausible Pitot-mean and orifice flow coefficient U/u_w (dimensionless), [low, high].
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 2
        maxItems: 2
      pitot_orifice_max_rel_diff:
        description: Largest |phi_Pitot / phi_orifice - 1| (dimensionless) before the scan is an error.
        type: number
        exclusiveMinimum: 0
      sheet_flow_max_rel_diff:
        description: Largest |phi_orifice / mean_flow of the run sheet - 1| (dimensionless) before a flag.
        type: number
        exclusiveMinimum: 0
      ambient_pressure_Pa:
        description: Physical range of the ambient pressure (Pa), [low, high].
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 2
        maxItems: 2
      ambient_temperature_K:
        description: Physical range of the ambient temperature (K), [low, high].
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 2
        maxItems: 2
      max_abs_screen_angle_deg:
        description: Largest |screen angle| (deg) in Scanivalve headers and manifest entries.
        type: number
        exclusiveMinimum: 0
      screen_angle_tolerance_deg:
        description: Largest difference (deg) between a manifest entry's screen_angle_deg and the file's own.
        type: number
        minimum: 0
      sheet_rtol:
        description: Relative tolerance (dimensionless) of numbers of the manifest's run mapping vs the run sheet.
        type: number
        minimum: 0
    additionalProperties: false
  spectra:
    type: object
    default: {}
    properties:
      nperseg: {type: integer, minimum: 16, default: 1024, description: "samples per Welch segment of the PSDs"}
      stall_limit: {type: number, exclusiveMinimum: 0, default: 0.15, description: "|δφ| (flow coefficient) that marks stall: a stall run's PSD uses the record before it"}
      prestall_revs: {type: number, exclusiveMinimum: 0, default: 2400, description: "rotor revolutions before stall in a stall run's PSD"}
    additionalProperties: false
  transfer:
    type: object
    default: {}
    properties:
      settle_s: {type: number, minimum: 0, default: 0.0, description: "record seconds (s) dropped after the forcing starts"}
      mode: {type: string, enum: [trim, strict], default: trim}
      freq_rtol: {type: number, exclusiveMinimum: 0, default: 0.002, description: "relative tolerance (dimensionless) of a run's forcing frequency vs its opset's"}
      anti_alias:
        description: "the DAQ's anti-alias filter divided out of the FRD (Butterworth order, cutoff Hz); null: none"
        default: {order: 4, cutoff_hz: 200.0}
        oneOf:
          - {type: "null"}
          - type: object
            properties:
              order: {type: integer, minimum: 1, default: 4}
              cutoff_hz: {type: number, exclusiveMinimum: 0, default: 200.0, description: "Hz"}
            additionalProperties: false
    additionalProperties: false
  stall:
    type: object
    default: {}
    properties:
      limit: {type: number, exclusiveMinimum: 0, default: 0.15, description: "|δφ| (flow coefficient) that marks the stall inception of a stall run"}
      hold_revs: {type: number, exclusiveMinimum: 0, default: 20, description: "rotor revolutions |δφ| must stay above the limit to count as stall"}
      phase_window_tau: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [-15.0, -5.0], description: "[start, end] of the pre-stall phase-speed fit (nondimensional time tau from stall onset)"}
    additionalProperties: false
  figures:
    type: object
    default: {}
    properties:
      model_points: {type: integer, minimum: 11, default: 161, description: "frequencies (-3..3 rotor frequencies) of the model curves of the transfer-function figures"}
    additionalProperties: false
additionalProperties: false
