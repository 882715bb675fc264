$schema: "https://json-schema.org/draft/2020-12/schema"
description: Section `control` of the stallscope config (active control, thesis Chapter 5; analysis.control).
type: object
definitions:
  ring:
    type: object
    properties:
      count: {type: integer, minimum: 1}
      first_angle_deg: {type: number, default: 0.0, description: "angle of the first sensor or actuator (deg)"}
      spacing_deg: {type: number, exclusiveMinimum: 0}
    required: [count]
    additionalProperties: false
  place:
    oneOf:
      - {type: string, enum: [rig]}
      - {$ref: "#/definitions/ring"}
  gains:
    type: object
    description: "kPQ = gain |k_pq| (AGV rad per flow coefficient x gain_scale), bPQ = spatial phase (deg)"
    patternProperties:
      "^[kb][0-9][0-9]$": {type: number}
    properties:
      base: {type: string}
      description: {type: string}
    additionalProperties: false
  distortion_list: {type: array, items: {type: string}, minItems: 1}
properties:
  rig: {type: string, description: "rig file: Table 5.1 (control.controllers) and the loop's dynamics"}
  max_harmonic: {type: integer, minimum: 0, maximum: 7, default: 3, description: "harmonics 0..max_harmonic sensed and commanded"}
  extra_controllers: {type: object, default: {}, additionalProperties: {$ref: "#/definitions/gains"}}
  loop_overrides:
    description: "loop settings replacing the rig file's (analysis.control.loop.LoopSettings.from_rig)"
    type: object
    default: {}
    properties:
      delay_samples: {type: integer, minimum: 0}
      filter_order: {type: integer, minimum: 0}
    additionalProperties: false
  layouts:
    type: object
    minProperties: 1
    additionalProperties:
      type: object
      properties:
        sensors: {$ref: "#/definitions/place", default: rig, description: "rig: the rig file's hot-wires"}
        actuators: {$ref: "#/definitions/place", default: rig, description: "rig: the rig file's AGVs"}
        station: {type: string, enum: [measurement, rotor1]}
        label: {type: string}
      required: [station]
      additionalProperties: false
  search:
    type: object
    properties:
      flow_range: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2, default: [0.40, 0.52], description: "mean-flow bracket [low, high] of the stall-point search (flow coefficient)"}
      step: {type: number, exclusiveMinimum: 0, default: 0.01, description: "flow-coefficient step of the scan before the bisection"}
      xtol: {type: number, exclusiveMinimum: 0, default: 1.0e-5, description: "flow-coefficient tolerance of the bisection"}
    additionalProperties: false
  table_5_2:
    type: object
    properties:
      reference: {type: string, default: uniform, description: "percentages relative to this distortion's open-loop stall point"}
      distortions: {$ref: "#/definitions/distortion_list"}
      rows:
        type: array
        minItems: 1
        items:
          type: object
          properties:
            label: {type: string}
            controller: {type: string}
            layout: {type: string, default: upstream_16, description: "a key of layouts"}
            distortions: {$ref: "#/definitions/distortion_list"}
            thesis_key: {type: string}
            rig_controller:
              description: "run-sheet controller of the row's stall runs (simulated rig column); default: the controller on upstream_16, else none"
              type: [string, "null"]
          required: [label, controller]
          additionalProperties: false
    required: [distortions, rows]
    additionalProperties: false
  root_locus:
    type: object
    properties:
      distortion: {type: string}
      offset_pct: {type: number}
      controllers: {type: array, items: {type: string}, minItems: 1}
      layout: {type: string, default: upstream_16, description: "a key of layouts"}
      n_gains: {type: integer, minimum: 2}
      window:
        description: "plot window [[Re min, Re max], [Im min, Im max]] (rotor frequencies)"
        default: [[-1.2, 0.1], [0.0, 1.6]]
        type: array
        minItems: 2
        maxItems: 2
        items: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
    required: [distortion, offset_pct, controllers, n_gains]
    additionalProperties: false
  offset_sweep:
    type: object
    properties:
      distortion: {type: string}
      controllers: {type: array, items: {type: string}, minItems: 1}
      layout: {type: string, default: upstream_16, description: "a key of layouts"}
      offsets_deg: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
      n_points: {type: integer, minimum: 2}
    required: [distortion, controllers, offsets_deg, n_points]
    additionalProperties: false
  critical_amplitude:
    type: object
    properties:
      distortion: {type: string}
      offset_pct: {type: number}
      characteristics: {type: array, items: {type: string, enum: [psi, psi_i]}, minItems: 1}
      rtol: {type: number, exclusiveMinimum: 0, default: 0.02, description: "relative tolerance (dimensionless) of the bisection on the amplitude"}
      t_end: {type: number, exclusiveMinimum: 0, default: 300.0, description: "simulated time (rotor time units)"}
    required: [distortion, offset_pct, characteristics]
    additionalProperties: false
  vane_limit:
    type: object
    properties:
      distortions: {$ref: "#/definitions/distortion_list"}
      controllers: {type: array, items: {type: string}, minItems: 1}
      layout: {type: string, default: upstream_16, description: "a key of layouts"}
      limits_deg: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      initial_amplitudes: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      n_samples: {type: integer, minimum: 10, default: 600}
    required: [distortions, controllers, limits_deg, initial_amplitudes]
    additionalProperties: false
  thesis_reference: {type: string}
required: [rig, layouts, search, table_5_2, root_locus, offset_sweep, thesis_reference]
additionalProperties: false
