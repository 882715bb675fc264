$schema: "https://json-schema.org/draft/2020-12/schema"
description: Section `simulation` of the stallscope config (rig simulator, analysis.rig; thesis Chapter 2).
type: object
definitions:
  pct_list: {type: array, items: {type: number}}
  labels: {type: array, items: {type: string}}
properties:
  campaigns_dir: {type: string}
  rig: {type: string}
  # the defaults below are the simulator's (analysis.rig; filled in by analysis.config.validate_config and
  # Snakemake's validate): code reads cfg[key] (tests/rig/test_simulation_schema_defaults.py)
  sim_rate_hz: {type: number, exclusiveMinimum: 0, default: 1000.0, description: "integer multiple of the 500 Hz DAQ rate"}
  preroll_s: {type: number, minimum: 0, default: 2.0}
  campaign_seed: {type: integer, default: 1996}
  campaign_start: {type: string, default: "1996-03-04T09:00:00"}
  n_steady: {type: integer, minimum: 2, default: 32}
  n_perturbation: {type: integer, minimum: 3, default: 16}
  process_noise:
    type: object
    default: {}
    properties:
      p_t1_rms: {type: number, minimum: 0, default: 0.004}
      harmonic_decay: {type: number, minimum: 0, default: 0.5}
      p_s6_rms: {type: number, minimum: 0, default: 0.004}
      f_min_rotor: {type: number, exclusiveMinimum: 0, default: 0.01}
    additionalProperties: false
  measurement_noise:
    type: object
    default: {}
    properties:
      white_rms: {type: number, minimum: 0, default: 0.003}
      one_over_f_rms: {type: number, minimum: 0, default: 0.003}
      f_min_rotor: {type: number, exclusiveMinimum: 0, default: 0.01}
      electronic_V: {type: number, minimum: 0, default: 0.0003}
    additionalProperties: false
  once_per_rev:
    type: object
    default: {}
    properties:
      uniform: {type: array, items: {type: number, minimum: 0}, minItems: 4, maxItems: 4,
                default: [0.0003, 0.0015, 0.0001, 0.0001]}
      per_dynamic_head: {type: array, items: {type: number, minimum: 0}, minItems: 4, maxItems: 4,
                         default: [0.001, 0.001, 0.002, 0.0008]}
    additionalProperties: false
  modulation:
    type: object
    default: {}
    properties: {epsilon: {type: number, minimum: 0, default: 0.5}}
    additionalProperties: false
  temperature:
    type: object
    default: {}
    properties:
      mean_K: {type: number, exclusiveMinimum: 0, default: 295.15}
      spread_K: {type: number, minimum: 0, default: 2.0}
      drift_K_per_hour: {type: number, default: 0.5}
    additionalProperties: false
  calibration:
    type: object
    default: {}
    properties:
      speeds_rpm: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 3, maxItems: 3,
                   default: [600.0, 1500.0, 2400.0]}
      flows: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 3, maxItems: 3,
              default: [0.50, 0.60, 0.78]}
      record_s: {type: number, exclusiveMinimum: 0, default: 2.0}
      turbulence_rms: {type: number, minimum: 0, default: 0.004}
    additionalProperties: false
  stall_model:
    type: object
    default: {}
    properties:
      phi_branch: {type: number, default: 0.30}
      phi_valley: {type: number, default: 0.10}
      psi_valley: {type: number, default: 0.35}
      reverse_curvature: {type: number, minimum: 0, default: 5.0}
      grid_step: {type: number, exclusiveMinimum: 0, default: 0.0005}
      detect_drop: {type: number, exclusiveMinimum: 0, default: 0.08}
      post_stall_s: {type: number, minimum: 0, default: 2.0}
    additionalProperties: false
  forced_second_order:
    description: "campaigns whose open-loop forced runs carry Eq. 5.10's second-order term of psi (analysis.rig.simulator)"
    type: array
    default: []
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
        # a programme runs the sections it gives (analysis.rig.campaign.plan_campaign); their optional keys default
        calibration: {type: object, properties: {distortions: {$ref: "#/definitions/labels", default: []}}}
        steady:
          type: object
          properties:
            distortions: {$ref: "#/definitions/labels", default: []}
            speed_line_flows: {type: array, items: {type: number, exclusiveMinimum: 0}, default: []}
            record_s: {type: number, exclusiveMinimum: 0, default: 2.0}
            profiles:
              type: object
              properties:
                distortions: {$ref: "#/definitions/labels", default: []}
                mean_flow: {type: number, exclusiveMinimum: 0}
                screen_step_deg: {type: number, exclusiveMinimum: 0}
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
            settle_s: {type: number, minimum: 0, default: 5.0}
            duration_s: {type: number, exclusiveMinimum: 0, default: 10.0, description: "a set's, unless the set gives its own"}
            frequencies: {type: array, items: {type: number, minimum: 0.1, maximum: 3.0}, default: [],
                          description: "a set's, unless the set gives its own"}
            sets:
              type: array
              default: []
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
                  controller: {type: string, enum: [none, HF, HFC, DF], default: none}
                  harmonics: {type: array, items: {type: integer, minimum: 0, maximum: 3}}
                  frequencies: {type: array, items: {type: number, minimum: 0.1, maximum: 3.0}}
                  duration_s: {type: number, exclusiveMinimum: 0}
                  directions:
                    description: "travelling-wave directions of harmonics >= 1 (the thesis used counter only; co gives positive frequencies)"
                    type: array
                    minItems: 1
                    uniqueItems: true
                    items: {type: string, enum: [counter, co]}
                    default: [counter]
                  rig_variant: {type: string, pattern: "^[A-Za-z][A-Za-z0-9_]*$", default: nominal,
                                description: "a key of rig_variants, or nominal (the design compressor)"}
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
                    default: [1.0]
                required: [distortions, harmonics]
                oneOf:
                  - {required: [offsets_pct]}
                  - {required: [mean_flows]}
                additionalProperties: false
            reference_sets:
              description: "closed-loop reference sets: per frequency 7 runs (h0; h1..h3 counter and co) for G = G2 G1^-1"
              type: array
              default: []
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
        closed_loop:
          type: object
          properties:
            distortions: {$ref: "#/definitions/labels", default: []}
            controllers: {type: array, items: {type: string}, default: []}
            offset_pct: {type: number}
            duration_s: {type: number, exclusiveMinimum: 0}
        stall:
          type: object
          properties:
            distortions: {$ref: "#/definitions/labels", default: []}
            start_offset_pct: {type: number}
            end_offset_pct: {type: number}
            settle_s: {type: number, minimum: 0}
            ramp_s: {type: number, exclusiveMinimum: 0}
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
