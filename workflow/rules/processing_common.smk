# Processing stage: run-sheet reading, paths and input functions (kept apart from the rules; lint).


PROC = config["processing"]
# the campaign processed (common.smk): a recorded campaign's folder, or the simulator's tree of a simulated one
PROC_CAMPAIGN = CAMPAIGN.name
PROC_RAW = CAMPAIGN.raw
PROC_INTERIM = Path(PROC["interim_dir"]) / PROC_CAMPAIGN
PROC_OUT = Path(PROC["processed_dir"]) / PROC_CAMPAIGN
PROC_TRUTH = CAMPAIGN.truth  # None for a recorded campaign: no ground truth, no recovery report
# the run sheet, read and validated by the project's reader (errors name the file, column and run);
# simulated: the committed sheet (identical to <raw>/runs.tsv), recorded: <campaign>/runs.tsv
PROC_SHEET_PATH = CAMPAIGN.run_sheet
PROC_RUNS = [str(r["run_id"]) for r in CAMPAIGN_ROWS]
PROC_KIND = {str(r["run_id"]): r["kind"] for r in CAMPAIGN_ROWS}
# the operating-point sets (analysis.processing.campaign.opsets) and the runs of each figure (figure_selection)
PROC_OPSETS = CAMPAIGN_PLAN["opsets"]
PROC_SEL = CAMPAIGN_PLAN["selection"]
PROC_DYNAMIC = [r for r in PROC_RUNS if PROC_KIND[r] in ("noise", "stall", "forced")]
PROC_SPECTRAL = [r for r in PROC_RUNS if PROC_KIND[r] in ("noise", "stall")]


@cache  # memoised, as the path helpers of common.smk
def proc_interim(run):
    return str(PROC_INTERIM / f"{run}.h5")


@cache
def proc_processed(run):
    return str(PROC_OUT / "runs" / f"{run}.h5")


@cache
def proc_spectrum(run):
    return str(PROC_OUT / "spectra" / f"{run}.npz")


@cache
def proc_frd(opset):
    return str(PROC_OUT / "frd" / f"{opset}.npz")


def proc_calibration_inputs(wildcards):
    return [proc_interim(r) for r in PROC_SEL.get("calibration_runs", [])]


def proc_opset_runs(wildcards):
    return [proc_processed(r) for r in PROC_OPSETS[wildcards.opset]]


def proc_opset_batches(wildcards):
    return proc_summaries(PROC_OPSETS[wildcards.opset])


PROC_SPECTRA_KEYS = ("psd_distorted", "psd_uniform", "psd_df", "psd_hf")


def proc_spectra_inputs(wildcards):
    return {k: proc_spectrum(PROC_SEL[k]) for k in PROC_SPECTRA_KEYS if PROC_SEL.get(k)}


def proc_spectra_batches(wildcards):
    return proc_summaries([PROC_SEL[k] for k in PROC_SPECTRA_KEYS if PROC_SEL.get(k)])


def proc_transfer_inputs(wildcards):
    """Every FRD a transfer figure uses: the opsets named by any selection key ``tf_*`` (a name or a list)."""
    names = set()
    for key, value in PROC_SEL.items():
        if key.startswith("tf_") and value:
            names |= {value} if isinstance(value, str) else set(value)
    return sorted(proc_frd(n) for n in names if n in PROC_OPSETS)


def proc_stall_inputs(wildcards):
    """What the stall figures read: the stall runs' processed files, the steady runs' interims, the calibration."""
    return {"stall": [proc_processed(r) for r in PROC_SEL.get("stall_runs", [])],
            "steady": [proc_interim(r) for r in PROC_SEL.get("steady_runs", [])],
            "calibration": str(PROC_OUT / "calibration.json")}


def proc_steady_inputs(wildcards):
    return unnamed(proc_interim(r) for r in PROC_SEL.get("steady_runs", []))


def proc_selected_batches(*keys):
    """The batch summaries covering the runs of the selection's lists ``keys`` (e.g. "stall_runs")."""
    return proc_summaries([r for k in keys for r in PROC_SEL.get(k, [])])


def proc_svg(figures):
    """The SVG beside each PNG (analysis.report.io.save_figure writes both): outputs too, so that they are in
    Snakemake's report (``snakemake --report``) and a missing one is an error."""
    return [report_product(str(Path(f).with_suffix(".svg"))) for f in figures]


def proc_md(table):
    """The Markdown beside a CSV table (analysis.report.io.write_table writes both)."""
    return report_product(str(Path(table).with_suffix(".md")))


@cache
def proc_report(run):
    return report_path(f"runs/{run}/report.html")


def proc_raw_files(run):
    """A run's raw files, the inputs of its batch (touching any of them re-runs the batch, and only it).

    Recorded campaign: every file of the run folder (they exist when the workflow is parsed, and a file added or
    removed is a change of the run). Simulated campaign: the manifest, which the simulator writes last for a run and
    rewrites with every re-simulation (the other files do not exist yet when a fresh campaign is parsed, and
    listing them later would change the input set and re-run every batch).
    """
    folder = PROC_RAW / run
    files = {str(folder / "manifest.yaml")}
    if CAMPAIGN.recorded and folder.is_dir():
        files |= {str(f) for f in folder.iterdir() if f.is_file() and not f.name.startswith(".")}
    return sorted(files)


# Settings each processing job uses (so that editing one section re-runs only the jobs that use it).
# (plausibility, consistency: optional blocks; absent = the thresholds of analysis.rigdata.plausibility/consistency)
PROC_INGEST_SETTINGS = {"rig": PROC["rig"], "plausibility": PROC.get("plausibility"), "consistency": PROC.get("consistency")}
PROC_RUN_SETTINGS = {k: PROC[k] for k in ("rig", "compressor", "n_harmonics", "calibration", "agv_sectors", "on_unusable_run",
                                          "spectra", "transfer") if k in PROC}

# The figure rules: the keys of config processing that analysis.processing.steps.make_*_figures read (directly and
# through _op / rig_settings; those present), and "model": Chapter 3's numerics (MODEL_NUMERICS, model.smk), with
# which the figures draw the XHG model beside the data.
PROC_FIGURE_KEYS = {
    "spectra": ("compressor",),
    "transfer": ("compressor", "main_distortion", "figures"),
    "steady": ("rig", "compressor", "main_distortion", "nominal_wheel_speed_m_s"),
    "stall": ("rig", "compressor", "stall", "spectra"),  # + hotwire_to_orifice_ratio (rig_settings: rig, compressor)
}
PROC_FIGURE_SETTINGS = {rule: {**{k: PROC[k] for k in keys if k in PROC}, "model": MODEL_NUMERICS}
                        for rule, keys in PROC_FIGURE_KEYS.items()}
# write_recovery_report reads the stall detection settings and the anti-alias filter (divided out of the estimates)
PROC_RECOVERY_SETTINGS = {"stall": PROC["stall"], "transfer": {"anti_alias": PROC["transfer"]["anti_alias"]}}
PROC_CALIBRATION_SETTINGS = {k: PROC[k] for k in ("rig", "compressor", "calibration") if k in PROC}
PROC_CALIBRATION_RUNS = set(PROC_SEL.get("calibration_runs", []))


def proc_batch_plan(runs, ingest):
    """Per run of a batch: what the batch job reads and writes (``ingest``: the batch also ingests its runs)."""
    plan = []
    for run in runs:
        kind = PROC_KIND[run]
        entry = {"run_id": run, "kind": kind, "interim": proc_interim(run), "report": proc_report(run)}
        if ingest:
            entry["run_dir"] = str(PROC_RAW / run)
        if kind in ("noise", "stall", "forced"):
            entry["processed"] = proc_processed(run)
        if kind in ("noise", "stall"):
            entry["spectrum"] = proc_spectrum(run)
        plan.append(entry)
    return plan


def proc_batch_outputs(plan):
    """The per-run outputs of a batch that Snakemake tracks: each run's report page (a target of its own,
    ``snakemake reports/runs/<run_id>/report.html``); the interim, processed and spectrum files are covered by the
    batch summary (SUMMARISED_FILES, common.smk)."""
    return {"report": [e["report"] for e in plan]}


def proc_batch_summary(batch, stage="batch"):
    """The summary a processing batch job writes last (analysis.jobs.write_summary: SHA-256 of every file of its
    runs: interim, processed, spectrum, report); ``stage="ingest"`` for the calibration batch's ingest job."""
    return str(PROC_OUT / "batches" / f"{batch}.{stage}.json")


def proc_summary_output(summary, plan):
    """The ``output`` of a batch job's description: its summary and the files the summary covers."""
    files = [e[k] for e in plan for k in ("interim", "processed", "spectrum", "report") if k in e]
    return {"summary": summary, "files": files}


def proc_batch_spec(name, batch, plan, ingest, log):
    params = {"runs": plan, "calibration": str(PROC_OUT / "calibration.json"), "settings": PROC_RUN_SETTINGS,
              "ingest_settings": PROC_INGEST_SETTINGS if ingest else None,
              "rows": [PROC_SHEET_ROWS[e["run_id"]] for e in plan]}
    return job_argument(name, {}, proc_summary_output(proc_batch_summary(batch), plan), params, log)


def proc_ingest_spec(name, batch, plan, log):
    params = {"runs": plan, "ingest_settings": PROC_INGEST_SETTINGS, "rows": [PROC_SHEET_ROWS[e["run_id"]] for e in plan]}
    files = [{"interim": e["interim"]} for e in plan]
    return job_argument(name, {}, proc_summary_output(proc_batch_summary(batch, "ingest"), files), params, log)


# Campaign-wide rules depend on the batch summaries, not on every run's files (see analysis.jobs): the batch of
# each run, and the summaries that cover a list of runs. The files themselves are passed as params.
PROC_BATCH_OF = {run: batch for batch, runs in BATCHES.items() for run in runs}
# each run's batch summary (a path built once per batch, not once per run of every list of runs)
PROC_SUMMARY_OF = {run: summary for batch, runs in BATCHES.items() for summary in [proc_batch_summary(batch)]
                   for run in runs}


def proc_summaries(runs):
    """The processing batch summaries covering ``runs`` (each batch's ``batch`` summary covers its runs' interim
    files too: the calibration batch's job reads the interims its ingest job wrote)."""
    return with_missing(sorted({PROC_SUMMARY_OF[r] for r in runs}))


PROC_SHEET_ROWS = {str(r["run_id"]): r for r in CAMPAIGN_ROWS}
