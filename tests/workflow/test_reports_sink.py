"""reports/ is a sink: no rule reads a file under the reports folder, except the report index that assembles it.

Read from the job list of a forced dry run (`snakemake -n -F`) of the ``ci`` campaign in the checkout (every job
with its resolved input files; nothing runs, nothing is written but Snakemake's own metadata). Intermediates — the
files a later rule reads — live under ``data_dir`` (config/config.yaml); an intermediate the report shows too is
copied into reports/ by a ``*_report_copy_*`` rule (docs/ARCHITECTURE.md, "Data flow").
"""

import re
from pathlib import Path

import yaml
from scratch import ROOT, run_snakemake

CI = "campaign={kind: simulated, name: ci}"
# rules allowed to read reports/: the index page (its inputs are the products it lists) and the target rule
SINK_READERS = {"report_index", "all"}
# (rule, path relative to the reports folder) still read from reports/, each with the stage file that moves it
KNOWN: dict[tuple[str, str], str] = {}


def _jobs(text: str) -> list[tuple[str, list[str], list[str]]]:
    """(rule, inputs, outputs) of every job of a non-quiet dry run's output."""
    jobs = []
    for block in re.split(r"\n(?=(?:local)?rule \w+:\n)", text):
        m = re.match(r"(?:local)?rule (\w+):\n", block)
        if not m:
            continue
        fields = dict(re.findall(r"^    (input|output): (.*)$", block, flags=re.M))
        jobs.append(
            (
                m.group(1),
                [f for f in fields.get("input", "").split(", ") if f],
                [f for f in fields.get("output", "").split(", ") if f],
            )
        )
    return jobs


def test_no_rule_reads_the_reports_folder():
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    reports, data = Path(config["reports_dir"]), Path(config["data_dir"])
    dry = run_snakemake(ROOT, "-n", "-F", "-j1", "--config", CI, timeout=300)
    assert dry.returncode == 0, dry.stderr[-3000:]
    jobs = _jobs(dry.stdout + dry.stderr)
    rules = {rule for rule, _, _ in jobs}
    # the parse found the stages' jobs (a format change of Snakemake's job list would leave nothing to check)
    assert {
        "model_stall_points",
        "model_thesis_comparison",
        "sysid_fit",
        "sysid_pole_zero_campaign",
        "control_table_5_2",
        "report_index",
    } <= rules, sorted(rules)
    read = {
        (rule, Path(f).relative_to(reports).as_posix())
        for rule, inputs, _ in jobs
        if rule not in SINK_READERS
        for f in inputs
        if Path(f).is_relative_to(reports)
    }
    assert read <= set(KNOWN), f"rules reading the reports folder (write it under {data}/): {sorted(read - set(KNOWN))}"
    assert set(KNOWN) <= read, f"no longer read from reports/ (remove from KNOWN): {sorted(set(KNOWN) - read)}"
    # the intermediates of the model and sysid stages are under data_dir, and what a copy rule publishes is one
    outputs = {rule: outs for rule, _, outs in jobs}
    assert all(Path(f).is_relative_to(data / "model") for f in outputs["model_stall_points"])
    assert all(Path(f).is_relative_to(data / "sysid" / "fits") for f in outputs["sysid_fit"])
    copies = {rule: (inputs, outs) for rule, inputs, outs in jobs if "_report_copy_" in rule}
    assert copies, "no report copy rule"
    for rule, (inputs, outs) in copies.items():
        assert (
            len(inputs) == len(outs) == 1
            and Path(inputs[0]).is_relative_to(data)
            and Path(outs[0]).is_relative_to(reports)
        ), (rule, inputs, outs)


def test_intermediates_inside_a_recorded_campaign_are_refused():
    """The recorded-campaign refusal (common.smk) checks every rule output, so it covers data_dir too."""
    sample = "data/raw/sample"
    proc = run_snakemake(
        ROOT,
        "-n",
        "-j1",
        "--quiet",
        "rules",
        "--config",
        f"campaign={{kind: recorded, path: {sample}}}",
        f"data_dir={sample}/derived",
        timeout=300,
    )
    assert proc.returncode != 0
    assert f"would be written inside the recorded campaign {sample}" in proc.stdout + proc.stderr
