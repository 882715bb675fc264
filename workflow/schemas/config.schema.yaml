$schema: "https://json-schema.org/draft/2020-12/schema"
description: stallscope top-level configuration. Each stage section has its own schema file.
type: object
properties:
  reports_dir: {type: string}
  logs_dir: {type: string}
  model: {type: object}
  simulation: {type: object}
  processing: {type: object}
  sysid: {type: object}
required: [model]
