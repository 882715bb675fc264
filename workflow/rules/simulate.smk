# Rig simulator (thesis Chapter 2; analysis.rig): a *simulated* campaign of raw instrument logs and its
# ground truth in the simulator's own tree <simulated_dir>/<campaign>/{raw,truth}, one Snakemake job per batch of
# runs of the committed run sheet config/campaigns/<campaign>.tsv (SIM_BATCHES, simulate_common.smk; known at
# parse time: no checkpoints), the campaign's model stall points (truth), and the rig-description products
# (Figs. 2.3, 2.4, Tables 2.1, 2.2; for every campaign kind). Every generated file is read by the same validating
# readers when the processing stage ingests its run (no separate validation job; `stallscope simulate validate`
# reads a campaign's files without processing them). A *recorded* campaign is never simulated: these rules
# then only make the rig-description products.


include: "simulate_common.smk"


if SIM_ACTIVE:

    rule simulate_run_sheet:
        input:
            sheet=SIM_SHEET,
        output:
            SIM_RAW / "runs.tsv",
        params:
            spec=step_spec(),
        log:
            log_path(f"simulate/{SIM_CAMPAIGN}/run_sheet.log"),
        priority: 50
        conda:
            ENV
        shell:
            step_job("analysis.rig.steps:simulate_run_sheet")


    # one job per batch: the runs of a batch simulated in one process, each run's logs and truth its own files
    for _batch, _runs in SIM_BATCHES.items():

        rule:
            name:
                rule_name("simulate_batch", _batch)
            input:
                # order only: the sheet copy must exist; its time stamp does not re-run the campaign (the batch's
                # own rows are in the job description, params.spec)
                sheet=ancient(SIM_RAW / "runs.tsv"),
                rig=SIM["rig"],
                compressor=config["model"]["compressor"],
            output:
                # first: looked up by the campaign-wide rules (outputs match in order); it covers every file of its
                # runs' raw and truth folders, on which the recovery report and parameter identification depend
                summary=sim_batch_summary(_batch),
                # each run's manifest (the simulator writes it last), the input of the run's processing batch
                manifests=[str(SIM_RAW / r / "manifest.yaml") for r in _runs],
                # files of its summary deleted since: the job re-runs (common.smk)
                **missing_outputs(sim_batch_summary(_batch), [str(SIM_RAW / r / "manifest.yaml") for r in _runs]),
            params:
                spec=simulate_batch_spec(_batch, _runs),
            log:
                log_path(f"simulate/{SIM_CAMPAIGN}/batch_{_batch}.log"),
            benchmark:
                f"{SIM_BENCH}/{SIM_CAMPAIGN}/batch_{_batch}.tsv"
            priority: 40
            conda:
                ENV
            shell:
                batch_job("analysis.rig.steps:simulate_batch")


    rule simulate_truth_campaign:
        input:
            sheet=SIM_SHEET,
            compressor=config["model"]["compressor"],
        output:
            SIM_TRUTH / "campaign.json",
        params:
            spec=step_spec(
                simulation=SIM,
            ),
        log:
            log_path(f"simulate/{SIM_CAMPAIGN}/truth_campaign.log"),
        benchmark:
            f"{SIM_BENCH}/{SIM_CAMPAIGN}/truth_campaign.tsv"
        priority: 10
        conda:
            ENV
        shell:
            step_job("analysis.rig.steps:simulate_truth_campaign")


rule simulate_rig_figures:
    input:
        rig=SIM["rig"],
    output:
        fig_2_3=report_product(report_path("figures/fig_2_3.png")),
        fig_2_3_svg=report_product(report_path("figures/fig_2_3.svg")),
        fig_2_4=report_product(report_path("figures/fig_2_4.png")),
        fig_2_4_svg=report_product(report_path("figures/fig_2_4.svg")),
        table_2_1=report_product(report_path("tables/table_2_1.csv")),
        table_2_1_md=report_product(report_path("tables/table_2_1.md")),
        table_2_2=report_product(report_path("tables/table_2_2.csv")),
        table_2_2_md=report_product(report_path("tables/table_2_2.md")),
    params:
        spec=step_spec(
            distortions=config["model"]["distortions"],
        ),
    log:
        log_path("simulate/rig_figures.log"),
    conda:
        ENV
    shell:
        step_job("analysis.rig.steps:simulate_rig_figures")


if SIM_ACTIVE:
    FINAL_OUTPUTS.append(str(SIM_TRUTH / "campaign.json"))
FINAL_OUTPUTS.extend(
    [
        report_path("figures/fig_2_3.png"),
        report_path("figures/fig_2_4.png"),
        report_path("tables/table_2_1.csv"),
        report_path("tables/table_2_2.csv"),
    ]
)
