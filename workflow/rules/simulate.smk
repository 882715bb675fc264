# Rig simulator (thesis Chapter 2; analysis.rig): a *simulated* campaign of raw instrument logs and its
# ground truth in the simulator's own tree <simulated_dir>/<campaign>/{raw,truth}, one Snakemake job per run of
# the committed run sheet config/campaigns/<campaign>.tsv (known at parse time: no checkpoints), a rule that
# validates every generated file with the readers, and the rig-description products (Figs. 2.3, 2.4,
# Tables 2.1, 2.2; for every campaign kind). A *recorded* campaign is never simulated: these rules then only
# make the rig-description products.
from analysis.rigdata.formats import read_run_sheet


validate(config["simulation"], "../schemas/simulation.schema.yaml")

SIM = config["simulation"]
SIM_ACTIVE = not CAMPAIGN.recorded
SIM_CAMPAIGN = CAMPAIGN.name
SIM_SHEET = str(CAMPAIGN.run_sheet)
SIM_RAW = CAMPAIGN.raw
SIM_TRUTH = CAMPAIGN.truth
SIM_BENCH = "benchmarks/results/simulate"
SIM_RUNS = list(read_run_sheet(SIM_SHEET)["run_id"]) if SIM_ACTIVE else []
SIM_VALIDATED = str(SIM_RAW / "validated.json")
SIM_MANIFESTS = [str(SIM_RAW / run / "manifest.yaml") for run in SIM_RUNS]


wildcard_constraints:
    sim_run=r"[A-Za-z0-9_.\-]+",


if SIM_ACTIVE:

    rule simulate_run_sheet:
        input:
            sheet=SIM_SHEET,
        output:
            SIM_RAW / "runs.tsv",
        log:
            log_path(f"simulate/{SIM_CAMPAIGN}/run_sheet.log"),
        conda:
            ENV
        script:
            "../scripts/simulate_run_sheet.py"


    rule simulate_run:
        input:
            sheet=SIM_RAW / "runs.tsv",
            rig=SIM["rig"],
            compressor=config["model"]["compressor"],
        output:
            manifest=SIM_RAW / "{sim_run}" / "manifest.yaml",
            truth=SIM_TRUTH / "{sim_run}" / "truth.h5",
        params:
            campaign=SIM_CAMPAIGN,
            simulation=SIM,
            model=config["model"],
        log:
            log_path(f"simulate/{SIM_CAMPAIGN}/{{sim_run}}.log"),
        benchmark:
            f"{SIM_BENCH}/{SIM_CAMPAIGN}/{{sim_run}}.tsv"
        conda:
            ENV
        script:
            "../scripts/simulate_run.py"


    rule simulate_validate:
        input:
            sheet=SIM_RAW / "runs.tsv",
            manifests=SIM_MANIFESTS,
        output:
            SIM_VALIDATED,
        log:
            log_path(f"simulate/{SIM_CAMPAIGN}/validate.log"),
        benchmark:
            f"{SIM_BENCH}/{SIM_CAMPAIGN}/validate.tsv"
        conda:
            ENV
        script:
            "../scripts/simulate_validate.py"


    rule simulate_truth_campaign:
        input:
            sheet=SIM_SHEET,
            compressor=config["model"]["compressor"],
        output:
            SIM_TRUTH / "campaign.json",
        params:
            simulation=SIM,
        log:
            log_path(f"simulate/{SIM_CAMPAIGN}/truth_campaign.log"),
        benchmark:
            f"{SIM_BENCH}/{SIM_CAMPAIGN}/truth_campaign.tsv"
        conda:
            ENV
        script:
            "../scripts/simulate_truth_campaign.py"


rule simulate_rig_figures:
    input:
        rig=SIM["rig"],
    output:
        fig_2_3=report_path("figures/fig_2_3.png"),
        fig_2_3_svg=report_path("figures/fig_2_3.svg"),
        fig_2_4=report_path("figures/fig_2_4.png"),
        fig_2_4_svg=report_path("figures/fig_2_4.svg"),
        table_2_1=report_path("tables/table_2_1.csv"),
        table_2_1_md=report_path("tables/table_2_1.md"),
        table_2_2=report_path("tables/table_2_2.csv"),
        table_2_2_md=report_path("tables/table_2_2.md"),
    params:
        distortions=config["model"]["distortions"],
    log:
        log_path("simulate/rig_figures.log"),
    conda:
        ENV
    script:
        "../scripts/simulate_rig_figures.py"


if SIM_ACTIVE:
    FINAL_OUTPUTS.extend([SIM_VALIDATED, str(SIM_TRUTH / "campaign.json")])
FINAL_OUTPUTS.extend(
    [
        report_path("figures/fig_2_3.png"),
        report_path("figures/fig_2_4.png"),
        report_path("tables/table_2_1.csv"),
        report_path("tables/table_2_2.csv"),
    ]
)
