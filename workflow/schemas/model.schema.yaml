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
      label: {type: string}
    required: [magnitude, extent_deg, center_deg]
    additionalProperties: false
properties:
  compressor: {type: string}
  n_steady: {type: integer, minimum: 2}
  n_perturbation: {type: integer, minimum: 1}
  steady_tolerance: {type: number, exclusiveMinimum: 0}
  dynamic_head_reference:
    oneOf:
      - {type: string, enum: [operating]}
      - {type: number, exclusiveMinimum: 0}
  keep_tau_perturbation: {type: boolean}
  stall_mode_max_harmonic: {type: integer, minimum: 0}
  dominant_zero_band: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
  distortions:
    type: object
    additionalProperties: {$ref: "#/definitions/distortion"}
  figures: {type: object}
  thesis_reference: {type: string}
required: [compressor, n_steady, n_perturbation, distortions]
additionalProperties: false
