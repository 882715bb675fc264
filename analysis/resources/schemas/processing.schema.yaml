$schema: "https://json-schema.org/draft/2020-12/schema"
description: Section `processing` of the stallscope config (measurement processing, thesis Chapter 4, §5.3, App. C).
type: object
properties:
  interim_dir: {type: string}
  processed_dir: {type: string}
  compressor: {type: string}
  rig: {type: string}
  main_distortion: {type: string}
  n_harmonics: {type: integer, minimum: 1, maximum: 7}
  agv_sectors: {type: boolean}
  nominal_wheel_speed_m_s: {type: number, exclusiveMinimum: 0}
  calibration:
    type: object
    properties:
      max_rel_error: {type: number, exclusiveMinimum: 0}
      max_out_of_range: {type: number, minimum: 0, maximum: 1}
      temperature_correction: {type: boolean}
    additionalProperties: false
  on_unusable_run: {type: string, enum: [flag, fail]}
  spectra:
    type: object
    properties:
      nperseg: {type: integer, minimum: 16}
      stall_limit: {type: number, exclusiveMinimum: 0}
      prestall_revs: {type: number, exclusiveMinimum: 0}
    additionalProperties: false
  transfer:
    type: object
    properties:
      settle_s: {type: number, minimum: 0}
      mode: {type: string, enum: [trim, strict]}
      freq_rtol: {type: number, exclusiveMinimum: 0}
      anti_alias:
        oneOf:
          - {type: "null"}
          - type: object
            properties:
              order: {type: integer, minimum: 1}
              cutoff_hz: {type: number, exclusiveMinimum: 0}
            additionalProperties: false
    additionalProperties: false
  stall:
    type: object
    properties:
      limit: {type: number, exclusiveMinimum: 0}
      hold_revs: {type: number, exclusiveMinimum: 0}
      phase_window_tau: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
    additionalProperties: false
  figures:
    type: object
    properties:
      model_points: {type: integer, minimum: 11}
    additionalProperties: false
additionalProperties: false
