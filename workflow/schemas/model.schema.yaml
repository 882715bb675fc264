$schema: "https://json-schema.org/draft/2020-12/schema"
description: Section `model` of the stallscope config (extended Hynes-Greitzer model, thesis Chapter 3).
type: object
definitions:
  distortion:
    type: object
    properties:
      magnitude: {type: number, minimum: 0, description: "total-pressure drop in inlet dynamic heads (Eq. 2.1)"}
      extent_deg: {type: number, exclusiveMinimum: 0, maximum: 360}
      center_deg: {type: number}
      label: {type: string, default: "", description: "legend label; empty = generated from magnitude and extent"}
    required: [magnitude, extent_deg, center_deg]
    additionalProperties: false
properties:
  compressor: {type: string}
  n_steady: {type: integer, minimum: 2}
  n_perturbation: {type: integer, minimum: 1}
  steady_tolerance: {type: number, exclusiveMinimum: 0, default: 1.0e-11, description: "steady-state residual, max-norm, nondimensional pressure"}
  dynamic_head_reference:
    default: operating
    description: "flow coefficient turning inlet dynamic heads into rho u_w^2 units (Eq. 2.2); operating = the operating point's mean flow"
    oneOf:
      - {type: string, enum: [operating]}
      - {type: number, exclusiveMinimum: 0}
  keep_tau_perturbation: {type: boolean, default: false, description: "keep the perturbation of tau_r(phi) that Eq. 3.63 drops"}
  stall_mode_max_harmonic: {type: integer, minimum: 0, default: 3, description: "a mode counts for stability if its dominant harmonic is <= this"}
  dominant_zero_band: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.5, 1.5], description: "rotor frequencies; the dominant zero of g11 is sought in this band"}
  distortions:
    type: object
    additionalProperties: {$ref: "#/definitions/distortion"}
  figures:
    type: object
    description: "Settings of the model figures; the keys below are read by workflow/rules/model.smk."
    properties:
      extent_sweep:
        type: object
        properties:
          distortion: {type: string}
          mean_flow: {type: number, exclusiveMinimum: 0}
          extents_deg: {type: array, items: {type: number, minimum: 0, maximum: 360}, minItems: 2, maxItems: 2}
          n_points: {type: integer, minimum: 2}
        required: [distortion, mean_flow, extents_deg, n_points]
      zero_sweep:
        type: object
        properties:
          mean_flow_range: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
          n_points: {type: integer, minimum: 2}
        required: [mean_flow_range, n_points]
      pole_zero_offset: {type: number, exclusiveMinimum: -1, description: "Fig 5.1 at phi_stall * (1 + offset)"}
      characteristics:
        type: object
        properties: {flow_range: {type: array, items: {type: number}, minItems: 2, maxItems: 2}, n_points: {type: integer, minimum: 2}}
        required: [flow_range, n_points]
      eigenvalue_map:
        type: object
        properties:
          distortion: {type: string}
          radius: {type: number, exclusiveMinimum: 0}
          max_mode_number: {type: integer, minimum: 0, default: 3}
        required: [distortion, radius]
      mode_shapes:
        type: object
        description: "figure id -> distortion name (neutral-stability mode shapes, Figs 3.4-3.6)"
        additionalProperties: {type: string}
      mode_shape_modes: {type: array, items: {type: integer, minimum: 0}, minItems: 1}
      mode_shape_harmonics: {type: integer, minimum: 1}
      zero_sweep_distortions: {type: array, items: {type: string}, minItems: 1}
      travelling_wave:
        type: object
        properties:
          distortion: {type: string}
          mode: {type: integer, minimum: 0}
          n_snapshots: {type: integer, minimum: 1}
          station: {type: string, enum: [measurement, face]}
        required: [distortion, mode, n_snapshots, station]
      pole_zero:
        type: object
        properties:
          distortion: {type: string}
          harmonics: {type: array, items: {type: integer, minimum: 0}, minItems: 1}
          radii: {type: array, items: {type: number, exclusiveMinimum: 0}}
          plot_radius: {type: number, exclusiveMinimum: 0}
        required: [distortion, harmonics, radii, plot_radius]
      speed_lines:
        type: object
        properties:
          figures: {type: object, additionalProperties: {type: string}}
          reference: {type: string}
          mean_flow_range: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
          n_points: {type: integer, minimum: 2}
        required: [figures, reference, mean_flow_range, n_points]
      convergence:
        type: object
        properties:
          distortion: {type: string}
          mean_flow: {type: number, exclusiveMinimum: 0}
          ladder:
            type: array
            minItems: 2
            items: {type: array, items: {type: integer, minimum: 1}, minItems: 2, maxItems: 2}
        required: [distortion, mean_flow, ladder]
  thesis_reference: {type: string}
required: [compressor, n_steady, n_perturbation, distortions]
additionalProperties: false
