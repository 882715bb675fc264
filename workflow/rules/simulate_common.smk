# Simulator stage: settings, paths and the batch job description (kept apart from the rules; lint).


SIM = config["simulation"]
SIM_ACTIVE = not CAMPAIGN.recorded
SIM_CAMPAIGN = CAMPAIGN.name
SIM_SHEET = str(CAMPAIGN.run_sheet)
SIM_RAW = CAMPAIGN.raw
SIM_TRUTH = CAMPAIGN.truth
SIM_BENCH = "benchmarks/results/simulate"
SIM_RUNS = [str(r["run_id"]) for r in CAMPAIGN_ROWS] if SIM_ACTIVE else []
# what a simulated run depends on besides its own row: the simulator's settings (not the programmes, which only
# make run sheets) and the compressor; the controllers' settings for closed-loop runs
SIM_SETTINGS = {k: v for k, v in SIM.items() if k not in ("programmes", "campaigns_dir")}
SIM_ROWS = {str(r["run_id"]): r for r in CAMPAIGN_ROWS} if SIM_ACTIVE else {}


def sim_batch_summary(batch):
    """The summary a simulate batch writes last (analysis.jobs.write_summary: SHA-256 of every file of its runs'
    raw and truth folders); what the campaign-wide rules depend on instead of every run's files."""
    return str(SIM_RAW.parent / "batches" / f"{batch}.json")


# The simulator's batches (analysis.processing.campaign.plan_batches, grouped by kind: a run's files do not depend
# on its batch; config workflow.simulate_batch_record_s / simulate_batch_max_runs): fewer, fatter jobs than the
# processing batches (BATCHES, common.smk), since a simulate job's start-up (imports, the model) is the dearer.
SIM_BATCHES = CAMPAIGN_PLAN["simulate_batches"] if SIM_ACTIVE else {}
SIM_SUMMARIES = [sim_batch_summary(b) for b in SIM_BATCHES]
SIM_BATCH_OF = {run: batch for batch, runs in SIM_BATCHES.items() for run in runs}


def sim_summaries(runs):
    """The simulate batch summaries covering ``runs`` (their raw and truth folders)."""
    return with_missing(sorted({sim_batch_summary(SIM_BATCH_OF[r]) for r in runs}))


def simulate_batch_spec(batch, runs):
    """The job description of one simulate batch (its rows are in it: editing a row re-runs only its batch)."""
    closed_loop = any(str(SIM_ROWS[r].get("controller", "none")) != "none" for r in runs)
    params = {"campaign": SIM_CAMPAIGN, "runs": runs, "rows": [SIM_ROWS[r] for r in runs],
              "raw_dir": str(SIM_RAW), "truth_dir": str(SIM_TRUTH),
              "config": {"simulation": SIM_SETTINGS, "model": {"compressor": config["model"]["compressor"]},
                         **({"control": config["control"]} if closed_loop else {})}}
    output = {"summary": sim_batch_summary(batch),
              "folders": [str(d / r) for r in runs for d in (SIM_RAW, SIM_TRUTH)]}
    return job_argument(rule_name("simulate_batch", batch), {"sheet": str(SIM_RAW / "runs.tsv")}, output, params,
                    log_path(f"simulate/{SIM_CAMPAIGN}/batch_{batch}.log"))
