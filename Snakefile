# stallscope: rotating-stall analysis pipeline (thin top level; logic lives in `analysis`).
import os

from snakemake.utils import min_version

# Small dense linear algebra: one BLAS thread per job, so that -j N uses N cores without oversubscription.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

min_version("8.0")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/model.smk"
include: "workflow/rules/control.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/processing.smk"
# after processing: system identification fits the processing stage's FRD files
include: "workflow/rules/sysid.smk"
# last: the report index depends on every product the stages above appended to FINAL_OUTPUTS
include: "workflow/rules/report.smk"


rule all:
    input:
        final_outputs(),


# A recorded campaign is never written: refuse, before any job runs, every rule output that could land in it.
refuse_outputs_in_recorded_campaign(workflow.rules)
