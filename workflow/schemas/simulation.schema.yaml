$schema: "https://json-schema.org/draft/2020-12/schema"
description: Section `simulation` of the stallscope config (rig simulator, analysis.rig; thesis Chapter 2).
type: object
definitions:
  pct_list: {type: array, items: {type: number}}
  labels: {type: array, items: {type: string}}
properties:
  campaigns_dir: {type: string}
  rig: {type: string}
  sim_rate_hz: {type: number, exclusiveMinimum: 0, description: "integer multiple of the 500 Hz DAQ rate"}
  preroll_s: {type: number, minimum: 0}
  campaign_seed: {type: integer}
  campaign_start: {type: string}
  n_steady: {type: integer, minimum: 2}
  n_perturbation: {type: integer, minimum: 3}
  process_noise:
    type: object
    properties:
      p_t1_rms: {type: number, minimum: 0}
      harmonic_decay: {type: number, minimum: 0}
      p_s6_rms: {type: number, minimum: 0}
      f_min_rotor: {type: number, exclusiveMinimum: 0}
    additionalProperties: false
  measurement_noise:
    type: object
    properties:
      white_rms: {type: number, minimum: 0}
      one_over_f_rms: {type: number, minimum: 0}
      f_min_rotor: {type: number, exclusiveMinimum: 0}
      electronic_V: {type: number, minimum: 0}
    additionalProperties: false
  once_per_rev:
    type: object
    properties:
      uniform: {type: array, items: {type: number, minimum: 0}, minItems: 4, maxItems: 4}
      per_dynamic_head: {type: array, items: {type: number, minimum: 0}, minItems: 4, maxItems: 4}
    additionalProperties: false
  modulation: {type: object, properties: {epsilon: {type: number, minimum: 0}}, additionalProperties: false}
  temperature:
    type: object
    properties:
      mean_K: {type: number, exclusiveMinimum: 0}
      spread_K: {type: number, minimum: 0}
      drift_K_per_hour: {type: number}
    additionalProperties: false
  calibration:
    type: object
    properties:
      speeds_rpm: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 3, maxItems: 3}
      flows: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 3, maxItems: 3}
      record_s: {type: number, exclusiveMinimum: 0}
      turbulence_rms: {type: number, minimum: 0}
    additionalProperties: false
  stall_model:
    type: object
    properties:
      phi_branch: {type: number}
      phi_valley: {type: number}
      psi_valley: {type: number}
      reverse_curvature: {type: number, minimum: 0}
      grid_step: {type: number, exclusiveMinimum: 0}
      detect_drop: {type: number, exclusiveMinimum: 0}
      post_stall_s: {type: number, minimum: 0}
    additionalProperties: false
  forced_second_order:
    description: "campaigns whose open-loop forced runs carry Eq. 5.10's second-order term of psi (analysis.rig.simulator)"
    type: array
    uniqueItems: true
    items: {type: string, pattern: "^[A-Za-z0-9_]+$"}
  rig_variants:
    description: "simulated compressors whose true parameters differ from the design (analysis.rig.variants)"
    type: object
    default: {}
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$", not: {const: nominal}}
    additionalProperties:
      type: object
      additionalProperties: {type: number}
  programmes:
    type: object
    additionalProperties:
      type: object
      properties:
        calibration: {type: object, properties: {distortions: {$ref: "#/definitions/labels"}}}
        steady: {type: object}
        noise:
          type: object
          properties:
            distortions: {$ref: "#/definitions/labels"}
            offsets_pct: {$ref: "#/definitions/pct_list"}
            duration_s: {type: number, exclusiveMinimum: 0}
          required: [distortions, offsets_pct, duration_s]
        forced:
          type: object
          properties:
            settle_s: {type: number, minimum: 0}
            duration_s: {type: number, exclusiveMinimum: 0}
            frequencies: {type: array, items: {type: number, minimum: 0.1, maximum: 3.0}}
            sets:
              type: array
              items:
                type: object
                properties:
                  distortions: {$ref: "#/definitions/labels"}
                  offsets_pct: {$ref: "#/definitions/pct_list"}
                  mean_flows:
                    description: "absolute operating points instead of offsets_pct (e.g. App. E at phi = 0.470)"
                    type: array
                    minItems: 1
                    items: {type: number, exclusiveMinimum: 0, maximum: 1.5}
                  controller: {type: string, enum: [none, HF, HFC, DF]}
                  harmonics: {type: array, items: {type: integer, minimum: 0, maximum: 3}}
                  frequencies: {type: array, items: {type: number, minimum: 0.1, maximum: 3.0}}
                  duration_s: {type: number, exclusiveMinimum: 0}
                  directions:
                    description: "travelling-wave directions of harmonics >= 1 (the thesis used counter only; co gives positive frequencies)"
                    type: array
                    minItems: 1
                    uniqueItems: true
                    items: {type: string, enum: [counter, co]}
                  rig_variant: {type: string, pattern: "^[A-Za-z][A-Za-z0-9_]*$", description: "a key of rig_variants (default nominal)"}
                  max_response:
                    description: "cap on the linear model's predicted response at the compressor face, max_p |g_pq| e^{-p x_m} x amplitude (flow coefficient)"
                    type: number
                    exclusiveMinimum: 0
                  amplitude_scales:
                    description: "amplitude variants: each scale x the (capped) amplitude is an operating-point set '<tag>_x<scale>' of its own"
                    type: array
                    minItems: 1
                    uniqueItems: true
                    items: {type: number, exclusiveMinimum: 0, maximum: 5}
                required: [distortions, harmonics]
                oneOf:
                  - {required: [offsets_pct]}
                  - {required: [mean_flows]}
                additionalProperties: false
            reference_sets:
              description: "closed-loop reference sets: per frequency 7 runs (h0; h1..h3 counter and co) for G = G2 G1^-1"
              type: array
              items:
                type: object
                properties:
                  distortions: {$ref: "#/definitions/labels"}
                  offsets_pct: {$ref: "#/definitions/pct_list"}
                  controller: {type: string, enum: [HF, HFC, DF]}
                  frequencies: {type: array, minItems: 1, items: {type: number, minimum: 0.1, maximum: 3.0}}
                  duration_s: {type: number, exclusiveMinimum: 0}
                required: [distortions, offsets_pct, controller, frequencies]
                additionalProperties: false
        closed_loop: {type: object}
        stall: {type: object}
        closed_loop_stall:
          description: "stall runs with a controller (Table 5.2, simulated rig): throttle ramp relative to the open-loop model stall point"
          type: object
          properties:
            start_offset_pct: {type: number}
            end_offset_pct: {type: number}
            settle_s: {type: number, minimum: 0}
            ramp_s: {type: number, exclusiveMinimum: 0}
            sets:
              type: array
              items:
                type: object
                properties:
                  distortions: {$ref: "#/definitions/labels"}
                  controllers: {type: array, minItems: 1, uniqueItems: true,
                                items: {type: string, enum: [HF, HFC, DF, HF-8, DF-8, LQG]}}
                required: [distortions, controllers]
                additionalProperties: false
          required: [start_offset_pct, end_offset_pct, settle_s, ramp_s, sets]
          additionalProperties: false
      additionalProperties: false
required: [campaigns_dir, rig, programmes]
additionalProperties: false
