$schema: "https://json-schema.org/draft/2020-12/schema"
description: Section `sysid` of the stallscope config (system identification, thesis App. D and E).
type: object
definitions:
  range: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
properties:
  synthetic:
    type: object
    properties:
      harmonics: {type: array, items: {type: integer, minimum: 0}, minItems: 1}
      frequency_range: {$ref: "#/definitions/range"}
      n_frequencies: {type: integer, minimum: 4}
      noise_rel: {type: number, minimum: 0}
      noise_floor: {type: number, exclusiveMinimum: 0}
      seed: {type: integer}
      points:
        type: object
        additionalProperties:
          type: object
          properties:
            distortion: {type: string}
            mean_flow: {type: number, exclusiveMinimum: 0}
          required: [distortion, mean_flow]
          additionalProperties: false
    required: [harmonics, frequency_range, n_frequencies, noise_rel, noise_floor, seed, points]
    additionalProperties: false
  fit:
    type: object
    properties:
      orders: {type: array, items: {type: integer, minimum: 1}, minItems: 2, maxItems: 2}
      pole_tolerance: {type: number, exclusiveMinimum: 0}
    required: [orders, pole_tolerance]
    additionalProperties: false
  figure_4_22:
    type: object
    properties:
      point: {type: string}
      radius: {type: number, exclusiveMinimum: 0, default: 3.0, description: "half-width of the pole-zero maps, rotor frequencies"}
    required: [point]
    additionalProperties: false
  bases:
    type: object
    default: {}
    properties:
      max_degree: {type: integer, minimum: 1, default: 8, description: "highest degree drawn in Figs. D.1 and D.2"}
      orders:
        type: array
        items: {type: integer, minimum: 1}
        minItems: 1
        default: [2, 4, 6, 8, 10, 12, 14, 16]
        description: "orders of the test systems whose SK conditioning is measured (basis_conditioning.csv)"
      decades: {type: number, exclusiveMinimum: 0, default: 3.0, description: "decades spanned by the test systems' poles"}
      seed: {type: integer, default: 7, description: "seed of the test system of order n is seed + n"}
    additionalProperties: false
  paramid:
    type: object
    properties:
      mean_flow: {type: number, exclusiveMinimum: 0}
      harmonics: {type: array, items: {type: integer, minimum: 0}, minItems: 1}
      frequency_range: {$ref: "#/definitions/range"}
      n_frequencies: {type: integer, minimum: 2}
      noise_rel: {type: number, exclusiveMinimum: 0}
      seed: {type: integer}
      confidence: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.95, description: "confidence level of table E.1's intervals"}
      rig_variant:
        type: string
        description: "the 'true' compressor of the model-generated data: a key of simulation.rig_variants"
      opset:
        type: string
        description: "operating-point set of the campaign whose uniform-flow FRD is identified (table_E_1, fig_E_1)"
    required: [mean_flow, harmonics, frequency_range, n_frequencies, noise_rel, seed, rig_variant, opset]
    additionalProperties: false
  measured:
    description: "name: FRD file (docs/frd-format.md) to fit"
    type: object
    default: {}
    additionalProperties: {type: string}
  fit_processing_frds: {type: boolean, default: true, description: "fit every FRD of the processing stage (table_sysid_campaign_g11)"}
required: [synthetic, fit, figure_4_22, paramid]
additionalProperties: false
