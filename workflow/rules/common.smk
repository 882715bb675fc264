# Helpers shared by all stages (config validation, the list of final outputs, path helpers).
# Keep this cheap: no HDF5 reads or model solves at parse time.
# Scheduling (`priority:` in the rules): the campaign's chain — run sheet, simulate (50, 40), ingest and
# calibration (40), batches (30), transfer functions and per-set fits (20), campaign figures and tables (10) —
# goes first; the campaign-independent model, control and synthetic-sysid jobs (6, 5, 0: the longest first) fill
# the other core. Without it Snakemake starts the independent jobs first and the chain, the critical path, runs
# alone at the end.
import json
import os
import sys
from functools import cache
from pathlib import Path

from snakemake.exceptions import WorkflowError
from snakemake.utils import update_config

from analysis import jobserver
from analysis.config import load_yaml, validate_config
from analysis.jobs import job_spec, rule_name, spec_argument
from analysis.processing.campaign import campaign_plan
from analysis.rigdata.campaign import check_outputs_outside, resolve_campaign
from analysis.scheduling import drop_default_rate_limiter

# A run of local jobs (not a dry run, lint, listing or another executor: analysis.jobserver.runs_local_jobs) starts
# the warm job server now: its imports overlap Snakemake's building of the DAG, and the first jobs are served too.
if workflow.is_main_process and jobserver.runs_local_jobs(sys.argv):
    jobserver.prestart()


# A local run drops the command line's default job rate limit (analysis.scheduling): its re-evaluation timers
# multiply with every finished job, each running a scheduling round while the cores are busy (Snakemake's own CPU in
# the ci campaign: 55 s -> 12 s on a loaded machine). A limit given on the command line or in a profile is kept.
onstart:
    drop_default_rate_limiter(workflow.scheduler, sys.argv)

# What the parse computes from the config's and the run sheet's contents alone (the validated config, the campaign
# plan) is kept here, keyed by those contents and the code (analysis.config.cached_json): a dry run whose inputs did
# not change skips the schema validator and pandas.
PARSE_CACHE = Path(".snakemake", "stallscope", "parse")


# The config: the workflow's file, then the command line's --configfile files and --config values over it, merged as
# Snakemake's `configfile:` directive merges them (snakemake.utils.update_config, in that order). Every file is read
# with the project's loader (libyaml), which refuses duplicate keys (naming the file, line and key) where Snakemake's
# reader keeps the last of two; the workflow's file is read once, not a second time by Snakemake's template engine.
WORKFLOW_CONFIGFILE = "config/config.yaml"
for _configfile in workflow.configfiles:  # the command line's (Snakemake has merged them into overwrite_config)
    load_yaml(_configfile, what="config file")
if not workflow.config_settings.replace_workflow_config:
    if os.path.exists(WORKFLOW_CONFIGFILE):
        workflow.configfiles.append(WORKFLOW_CONFIGFILE)
        update_config(config, load_yaml(WORKFLOW_CONFIGFILE, what="config file"))
    elif not workflow.configfiles:
        raise WorkflowError(f"the workflow's config file {WORKFLOW_CONFIGFILE} is missing (run from the checkout)")
    update_config(config, workflow.config_settings.overwrite_config)
# The whole config against the schemas (workflow/schemas/: the top level, then every section), the schemas'
# defaults filled in, in place — the one validator the CLI uses too (analysis.config.validate_config; it fills the
# defaults exactly as snakemake.utils.validate does, tests/cli/test_config_defaults.py) and reads the six schemas
# with libyaml in one pass, where Snakemake's validate would read each through its template engine at every parse.
validate_config(config, source=", ".join(map(str, workflow.configfiles)) or "config", cache=PARSE_CACHE)

# The campaign processed: recorded (a lab's folder, never written) or simulated (the simulator's own tree).
CAMPAIGN = resolve_campaign(config)
# Its run sheet, read and validated by the project's reader (errors name the file, column and run; simulated: the
# committed sheet, recorded: <campaign>/runs.tsv), and what the stages plan from it (analysis.processing.campaign.
# campaign_plan): the runs processed together, one job per batch (plan_batches: a job's fixed cost, process start
# and imports, is paid per batch, not per run; config workflow.batch_record_s, batch_max_runs), the simulator's
# batches (grouped by kind, with their own budget: fewer, fatter jobs, since a simulate job's start-up is the
# dearer), the operating-point sets and the runs of each figure.
# (validate_config above filled in the schemas' defaults: config["workflow"] and the folders are always there)
WORKFLOW = config["workflow"]
CAMPAIGN_PLAN = campaign_plan(
    CAMPAIGN.run_sheet,
    batches={"record_s": WORKFLOW["batch_record_s"], "max_runs": WORKFLOW["batch_max_runs"]},
    simulate_batches=None if CAMPAIGN.recorded else {"record_s": WORKFLOW["simulate_batch_record_s"],
                                                     "max_runs": WORKFLOW["simulate_batch_max_runs"]},
    main_distortion=config["processing"]["main_distortion"],
    cache=PARSE_CACHE,
)
# the sheet's rows (dicts, in sheet order) and the processing batches ({batch: [run ids]})
CAMPAIGN_ROWS = CAMPAIGN_PLAN["rows"]
BATCHES = CAMPAIGN_PLAN["batches"]

REPORTS = Path(config["reports_dir"])
# the stages' intermediates (every file that a later job reads); REPORTS is a sink, read by report_index only
DATA = Path(config["data_dir"])
LOGS = Path(config["logs_dir"])
ENV = "../envs/stallscope.yaml"

# Every stage's .smk file appends its final outputs (figures/tables for the report) here.
FINAL_OUTPUTS = []
# Intermediates the report shows too, copied into reports/ so that the reports folder is self-contained and no rule
# reads it: report path -> (stage, intermediate under data/). Each stage adds its own; report.smk makes one rule
# per entry, <stage>_report_copy_<file name>.
REPORT_COPIES = {}


def final_outputs():
    """All final products, plus the report index that lists them."""
    return FINAL_OUTPUTS + [str(REPORTS / "index.html")]


# The path helpers are memoised (functools.cache): the per-run ones are called thousands of times at parse and by
# the input and params functions of the campaign-wide jobs, and a pathlib join costs ~10 us.
@cache
def report_path(name):
    """Path of a report product, e.g. report_path('figures/fig_3_2.png')."""
    return str(REPORTS / name)


@cache
def data_path(name):
    """Path of an intermediate (a file a later rule reads), e.g. data_path('model/stall_points.json')."""
    return str(DATA / name)


# the processing stage's detected stall point per stall run (processing_figures_stall), read by control_table_5_2
# (the control stage is included before processing)
STALL_POINTS_EXPERIMENT = data_path("processing/stall_points_experiment.csv")


@cache
def log_path(name):
    return str(LOGS / name)


def batch_job(target):
    """The shell command of a batch job: the light runner analysis.jobs (no Snakemake import in the job)."""
    return f"python -m analysis.jobs {target} {{params.spec:q}}"


def step_job(target):
    """The shell command of a one-step rule: the light runner analysis.jobs calls `target(job)` (a stage's
    steps.py function) with the job described by `params.spec` (step_spec) and the rule's log: no Snakemake import
    and no pickled `snakemake` object in the job, which a `script:` job pays ~1 s for before any science."""
    return f"python -m analysis.jobs {target} {{params.spec:q}} --log {{log:q}}"


# A long job description (a batch's runs) goes to a content-addressed file, named on the command line
# (analysis.jobs.spec_argument): Snakemake stores each job's command and params with every one of its output files.
SPEC_DIR = Path(".snakemake", "stallscope", "specs")


def job_argument(*args, **kwargs):
    """The runner's spec argument (inline JSON, or @file when long) of analysis.jobs.job_spec(*args, **kwargs)."""
    return spec_argument(job_spec(*args, **kwargs), SPEC_DIR)


def step_spec(inject=None, reads=None, **settings):
    """`params.spec` of a one-step rule: the JSON job description (analysis.jobs.job_spec) of the rule's named
    inputs and outputs, its wildcards and `settings` (each a value, or a function of the wildcards as Snakemake's
    params; in the config's order, as a script job saw them); `inject` names objects the runner imports for the
    step ({keyword: "analysis.<module>:<name>"}). `reads`: the job's inputs when they are not the rule's — per-run
    files that the rule depends on through the batch summaries covering them (the rule's inputs), as named entries
    ({name: path or list}; `unnamed(paths)` for positional ones), or a function of the wildcards giving them."""
    def spec(wildcards, input, output):
        params = {k: v(wildcards) if callable(v) else v for k, v in settings.items()}
        files = _job_entries(input) if reads is None else reads(wildcards) if callable(reads) else reads
        return job_argument("", files, _job_entries(output), params,
                            wildcards=dict(wildcards.items()), inject=inject, sort_keys=False)
    return spec


def unnamed(paths):
    """Positional job inputs (`reads` of step_spec): what a rule's unnamed input list gives the job."""
    return {f"_{k}": str(p) for k, p in enumerate(paths)}


def _job_entries(files):
    """A rule's inputs or outputs as named entries in order (an unnamed one is called `_<position>`; a named list
    stays one entry), what analysis.jobs.Job's NamedList gives back by name and by position."""
    return {name if name is not None else f"_{k}": list(item) if isinstance(item, list) else str(item)
            for k, (name, item) in enumerate(files._allitems())}


# Files a batch job writes that Snakemake does not track one by one: the batch's summary covers them (its SHA-256 of
# each), and the rules that read them depend on the summary (the files go in their job descriptions). Declaring
# them as outputs cost every dry run a lookup, a stat and a metadata record per file (~3,000 in the default
# campaign). Each stage appends its batches' files; the recorded-campaign refusal checks them as outputs.
SUMMARISED_FILES = []


# A file a batch summary lists that was deleted since (by hand): {summary: [files]}, filled as the batch rules are
# defined (missing_outputs). The batch declares them as outputs, and every job depending on its summary requests them
# (with_missing), as the final target does: Snakemake re-runs the batch, which writes them again.
MISSING_SUMMARISED = {}


def missing_outputs(summary, declared=()):
    """`{"missing": [...]}`: the files `summary` (an existing batch summary) lists that are gone, but those in
    `declared` (the batch's own declared outputs), to declare as outputs of the batch too; {} when the summary does
    not exist yet or every file is there (a stat per file: ~30 ms in the default campaign)."""
    try:
        with open(summary, encoding="utf-8") as fh:
            listed = json.load(fh)["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return {}  # no summary yet (the batch will run), or not one of ours: the batch job rewrites it
    declared = set(map(str, declared))
    missing = sorted(f for f in listed if f not in declared and not os.path.exists(f))
    if not missing:
        return {}
    MISSING_SUMMARISED[str(summary)] = missing
    FINAL_OUTPUTS.extend(missing)
    return {"missing": missing}


def with_missing(summaries):
    """Batch summaries as a job's inputs, and the files they list that are gone (MISSING_SUMMARISED): requested by
    the job, they make Snakemake re-run the batch first."""
    return summaries + [f for s in summaries for f in MISSING_SUMMARISED.get(s, ())]


def refuse_outputs_in_recorded_campaign(rules):
    """Fail at parse time, before any job runs, if any rule's output (or a file a batch summary covers) could land
    inside a recorded campaign."""
    if not CAMPAIGN.recorded:
        return
    outputs = [str(o) for r in rules for o in list(r.output) + list(r.log) + ([r.benchmark] if r.benchmark else [])]
    check_outputs_outside(CAMPAIGN, outputs + SUMMARISED_FILES)


# Snakemake's report (`snakemake --report report.zip`): every catalogued product marked with report(), caption and
# chapter from workflow/report/catalog/*.yaml (analysis.report.catalog). Caption files are derived, written under
# .snakemake/ at parse time (Snakemake reads a caption from a file).
from analysis.report.catalog import SnakemakeCatalog

REPORT_CATALOG = SnakemakeCatalog(Path(workflow.basedir, "workflow", "report", "catalog"),
                                  Path(workflow.basedir, "workflow", "report", "chapters.yaml"),
                                  Path(".snakemake", "stallscope", "report_captions"))


def report_product(path):
    """`path` marked for the Snakemake report with its catalog caption and chapter; unchanged if not catalogued."""
    try:
        rel = Path(path).relative_to(REPORTS).as_posix()
    except ValueError:
        return path
    mark = REPORT_CATALOG.mark(rel)
    if mark is None:
        return path
    return report(path, caption=mark.caption, category=mark.category, subcategory=mark.subcategory, labels=mark.labels)
