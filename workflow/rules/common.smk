# Helpers shared by all stages (config validation, the list of final outputs, path helpers).
# Keep this cheap: no HDF5 reads or model solves at parse time.
from pathlib import Path

from snakemake.utils import validate

from analysis.config import load_yaml
from analysis.rigdata.campaign import check_outputs_outside, resolve_campaign


# Snakemake's own YAML reader keeps the last of two equal keys: read every config file once with the project's
# loader, which refuses duplicate keys (naming the file, line and key).
for _configfile in workflow.configfiles:
    load_yaml(_configfile, what="config file")
validate(config, schema="../schemas/config.schema.yaml")

# The campaign processed: recorded (a lab's folder, never written) or simulated (the simulator's own tree).
CAMPAIGN = resolve_campaign(config)

REPORTS = Path(config.get("reports_dir", "reports"))
LOGS = Path(config.get("logs_dir", "logs"))
ENV = "../envs/stallscope.yaml"

# Every stage's .smk file appends its final outputs (figures/tables for the report) here.
FINAL_OUTPUTS = []


def final_outputs():
    """All final products, plus the report index that lists them."""
    return FINAL_OUTPUTS + [str(REPORTS / "index.html")]


def report_path(name):
    """Path of a report product, e.g. report_path('figures/fig_3_2.png')."""
    return str(REPORTS / name)


def log_path(name):
    return str(LOGS / name)


def parent_of_output(wildcards, output):
    """Folder of a rule's first output (for params that name an output folder)."""
    return str(Path(output[0]).parent)


def parent_of_catalog(wildcards, input):
    """Folder of the report catalog files (the rule's `catalog` input)."""
    return str(Path(input.catalog[0]).parent)


def refuse_outputs_in_recorded_campaign(rules):
    """Fail at parse time, before any job runs, if any rule's output could land inside a recorded campaign."""
    outputs = [str(o) for r in rules for o in list(r.output) + list(r.log) + ([r.benchmark] if r.benchmark else [])]
    check_outputs_outside(CAMPAIGN, outputs)
