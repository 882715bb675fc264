# Simulator stage: settings, paths and the batch job description (kept apart from the rules; lint).


validate(config["simulation"], "../schemas/simulation.schema.yaml")

SIM = config["simulation"]
SIM_ACTIVE = not CAMPAIGN.recorded
SIM_CAMPAIGN = CAMPAIGN.name
SIM_SHEET = str(CAMPAIGN.run_sheet)
SIM_RAW = CAMPAIGN.raw
SIM_TRUTH = CAMPAIGN.truth
SIM_BENCH = "benchmarks/results/simulate"
SIM_RUNS = [str(r) for r in CAMPAIGN_SHEET["run_id"]] if SIM_ACTIVE else []
SIM_VALIDATED = str(SIM_RAW / "validated.json")
SIM_MANIFESTS = [str(SIM_RAW / run / "manifest.yaml") for run in SIM_RUNS]
# what a simulated run depends on besides its own row: the simulator's settings (not the programmes, which only
# make run sheets) and the compressor; the controllers' settings for closed-loop runs
SIM_SETTINGS = {k: v for k, v in SIM.items() if k not in ("programmes", "campaigns_dir")}
SIM_ROWS = {str(r["run_id"]): r for r in CAMPAIGN_SHEET.to_dict("records")} if SIM_ACTIVE else {}


def simulate_batch_spec(batch, runs):
    """The job description of one simulate batch (its rows are in it: editing a row re-runs only its batch)."""
    closed_loop = any(str(SIM_ROWS[r].get("controller", "none")) != "none" for r in runs)
    params = {"campaign": SIM_CAMPAIGN, "runs": runs, "rows": [SIM_ROWS[r] for r in runs],
              "raw_dir": str(SIM_RAW), "truth_dir": str(SIM_TRUTH),
              "config": {"simulation": SIM_SETTINGS, "model": {"compressor": config["model"]["compressor"]},
                         **({"control": config.get("control", {})} if closed_loop else {})}}
    return job_spec(rule_name("simulate_batch", batch), {"sheet": str(SIM_RAW / "runs.tsv")}, {}, params,
                    log_path(f"simulate/{SIM_CAMPAIGN}/batch_{batch}.log"))
