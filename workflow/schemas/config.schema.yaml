$schema: "https://json-schema.org/draft/2020-12/schema"
description: stallscope top-level configuration. Each stage section has its own schema file.
type: object
properties:
  reports_dir: {type: string, default: reports, description: "the report's products (a sink: read by no rule but the report index)"}
  logs_dir: {type: string, default: logs, description: "job logs <logs_dir>/<stage>/"}
  campaign:
    description: the campaign to process (analysis.rigdata.campaign)
    type: object
    properties:
      kind: {type: string, enum: [simulated, recorded]}
      name: {type: string, pattern: "^[A-Za-z0-9_.\\-]+$", description: "simulated: a programme with a committed run sheet (a recorded campaign is named by its folder)"}
      path: {type: string, description: "recorded: the campaign folder (runs.tsv + run folders), never written"}
    required: [kind]
    additionalProperties: false
  simulated_dir: {type: string, default: data/simulated, description: "simulated campaigns: <simulated_dir>/<name>/{raw,truth}"}
  data_dir: {type: string, default: data, description: "the stages' intermediates (files a later rule reads): <data_dir>/<stage>/ (model, sysid); reports_dir is a sink, never read by a rule"}
  workflow:
    description: how runs are grouped into workflow jobs (analysis.processing.campaign.plan_batches)
    type: object
    default: {}
    properties:
      batch_record_s: {type: number, exclusiveMinimum: 0, default: 600.0, description: "record seconds (duration_s) per batch job (s)"}
      batch_max_runs: {type: integer, minimum: 1, default: 64, description: "runs per batch job"}
      simulate_batch_record_s: {type: number, exclusiveMinimum: 0, default: 1200.0, description: "record seconds per simulate batch job (s; the simulator's batches group runs by kind only)"}
      simulate_batch_max_runs: {type: integer, minimum: 1, default: 128, description: "runs per simulate batch job"}
    additionalProperties: false
  model: {type: object}
  simulation: {type: object}
  processing: {type: object}
  sysid: {type: object}
  control: {type: object}
required: [model, campaign]
additionalProperties: false
