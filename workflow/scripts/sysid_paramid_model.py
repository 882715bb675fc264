"""Snakemake script: parameter identification (App. E) on model-generated uniform-flow data (table/Fig. E.1 _model) (analysis.sysid.steps.sysid_paramid_model)."""

from analysis.rig.variants import variant_compressor  # the workflow joins the simulator's variants and sysid
from analysis.sysid.steps import sysid_paramid_model
from analysis.stepscript import run

run(snakemake, sysid_paramid_model, variant_compressor=variant_compressor)  # noqa: F821
