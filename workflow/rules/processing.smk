# Measurement processing (thesis Chapter 4, §5.3, App. C): raw rig logs -> interim HDF5 -> calibrated
# harmonics -> spectra and transfer functions -> figures with the model beside them, and one report per run.
# Rules run over the campaign's run sheet, read here at parse time (pandas, cheap). All science lives in
# analysis.processing; each campaign-wide rule runs one step of analysis.processing.steps through the light runner
# (step_job/step_spec, common.smk).


include: "processing_common.smk"


PROC_FIGS_SPECTRA = [report_path(f"figures/{f}.png") for f in ("fig_4_15", "fig_4_16", "fig_4_17", "fig_5_3", "fig_5_4")]
PROC_FIGS_TRANSFER = [report_path(f"figures/fig_{n}.png") for n in ("4_18", "4_19", "4_20", "4_21", "4_23", "4_24", "4_25",
                                                                     "4_26", "5_6", "C_4")]
# fig_4_7, fig_4_8, fig_4_10 and table_4_1 of the model stage are model-only; the measured versions (model
# beside data) carry the suffix "_experiment".
PROC_FIGS_STALL = [report_path(f"figures/fig_{n}.png") for n in ("4_10_experiment", "4_12", "4_13", "4_14")]
PROC_FIGS_STEADY = [report_path(f"figures/fig_{n}.png") for n in ("4_1", "4_2", "4_3", "4_6", "4_7_experiment", "4_8_experiment")]


if PROC_RUNS:
    FINAL_OUTPUTS.extend(PROC_FIGS_SPECTRA + PROC_FIGS_TRANSFER + PROC_FIGS_STALL + PROC_FIGS_STEADY)
    FINAL_OUTPUTS.extend([report_path("figures/fig_2_5.png"), report_path("tables/table_4_1_experiment.csv"),
                          report_path("tables/snr_harmonics.csv"), report_path("tables/data_quality.csv"),
                          report_path("tables/stall_points_experiment.csv")])
    if PROC_TRUTH is not None:  # ground-truth recovery: simulated campaigns only
        FINAL_OUTPUTS.append(report_path("processing/recovery.html"))
    # every run report, through its batch's summary (one target per batch: the DAG's output lookup per file was
    # the bulk of a dry run)
    FINAL_OUTPUTS.extend(proc_batch_summary(b) for b in BATCHES)


# The per-run chain, one job per batch of runs (BATCHES, common.smk): ingest (raw logs -> interim HDF5) ->
# calibrate -> complex harmonics -> spectra (noise, stall) -> the run report, each run's products its own files.
# The calibration runs' batch is ingested by a job of its own, since every other run needs the calibration they
# give; the other batches ingest and process in one job. Touching or editing one run re-runs only its batch.
for _batch, _runs in BATCHES.items():
    _separate = bool(PROC_CALIBRATION_RUNS & set(_runs))

    if _separate:

        rule:
            name:
                rule_name("processing_ingest", _batch)
            input:
                raw=[f for r in _runs for f in proc_raw_files(r)],
                rig=PROC["rig"],
            output:
                summary=proc_batch_summary(_batch, "ingest"),
                # the calibration runs' interim files, the calibration's inputs (a handful: declared)
                interim=[proc_interim(r) for r in _runs],
                # files of its summary deleted since: the job re-runs (common.smk)
                **missing_outputs(proc_batch_summary(_batch, "ingest"), [proc_interim(r) for r in _runs]),
            params:
                spec=proc_ingest_spec(rule_name("processing_ingest", _batch), _batch, proc_batch_plan(_runs, True),
                                      log_path(f"processing/ingest_{_batch}.log")),
            log:
                log_path(f"processing/ingest_{_batch}.log"),
            benchmark:
                log_path(f"processing/benchmarks/ingest_{_batch}.tsv")
            priority: 40
            conda:
                ENV
            shell:
                batch_job("analysis.processing.steps:ingest_batch")

    _plan = proc_batch_plan(_runs, not _separate)
    SUMMARISED_FILES.extend(e[k] for e in _plan for k in ("interim", "processed", "spectrum") if k in e)

    rule:
        name:
            rule_name("processing_batch", _batch)
        input:
            raw=[] if _separate else [f for r in _runs for f in proc_raw_files(r)],
            ingest=with_missing([proc_batch_summary(_batch, "ingest")]) if _separate else [],
            calibration=str(PROC_OUT / "calibration.json"),
            rig=PROC["rig"],
            compressor=PROC["compressor"],
        output:
            # the summary first: the campaign-wide rules look it up, and Snakemake matches a rule's outputs in order;
            # it covers the runs' interim, processed and spectrum files (SUMMARISED_FILES, common.smk)
            summary=proc_batch_summary(_batch),
            **proc_batch_outputs(_plan),
            # files of its summary deleted since: the job re-runs (common.smk)
            **missing_outputs(proc_batch_summary(_batch), proc_batch_outputs(_plan)["report"]),
        params:
            spec=proc_batch_spec(rule_name("processing_batch", _batch), _batch, _plan, not _separate,
                                 log_path(f"processing/batch_{_batch}.log")),
        log:
            log_path(f"processing/batch_{_batch}.log"),
        benchmark:
            log_path(f"processing/benchmarks/batch_{_batch}.tsv")
        priority: 30
        conda:
            ENV
        shell:
            batch_job("analysis.processing.steps:process_batch")


rule processing_data_quality:
    input:
        batches=proc_summaries(PROC_RUNS),
    output:
        csv=report_product(report_path("tables/data_quality.csv")),
        md=report_product(report_path("tables/data_quality.md")),
    params:
        spec=step_spec(
            sheet=str(PROC_SHEET_PATH),
            interim={r: proc_interim(r) for r in PROC_RUNS},
            processed={r: proc_processed(r) for r in PROC_DYNAMIC},
        ),
    log:
        log_path("processing/data_quality.log"),
    priority: 10
    conda:
        ENV
    shell:
        step_job("analysis.processing.steps:processing_data_quality")


rule processing_calibration:
    input:
        proc_calibration_inputs,
    output:
        calibration=str(PROC_OUT / "calibration.json"),
        figure=report_product(report_path("figures/fig_2_5.png")),
        figure_svg=proc_svg([report_path("figures/fig_2_5.png")]),
        table=report_product(report_path("tables/hotwire_calibration.csv")),
    params:
        spec=step_spec(
            proc=PROC_CALIBRATION_SETTINGS,
        ),
    log:
        log_path("processing/calibration.log"),
    benchmark:
        log_path("processing/benchmarks/calibration.tsv")
    priority: 40
    conda:
        ENV
    shell:
        step_job("analysis.processing.steps:processing_calibration")


rule processing_transfer:
    input:
        proc_opset_batches,
    output:
        str(PROC_OUT / "frd" / "{opset}.npz"),
    params:
        spec=step_spec(
            processed=proc_opset_runs,
            transfer=PROC["transfer"],
            sheet=str(PROC_SHEET_PATH),
        ),
    log:
        log_path("processing/transfer_{opset}.log"),
    benchmark:
        log_path("processing/benchmarks/transfer_{opset}.tsv")
    priority: 20
    conda:
        ENV
    shell:
        step_job("analysis.processing.steps:processing_transfer")


rule processing_figures_spectra:
    input:
        proc_spectra_batches,  # the selected runs' spectra, through their batch summaries
    output:
        figures=[report_product(f) for f in PROC_FIGS_SPECTRA],
        svg=proc_svg(PROC_FIGS_SPECTRA),
        snr=report_product(report_path("tables/snr_harmonics.csv")),
        snr_md=proc_md(report_path("tables/snr_harmonics.csv")),
    params:
        spec=step_spec(
            reads=proc_spectra_inputs,
            proc=PROC_FIGURE_SETTINGS["spectra"],
            selection=PROC_SEL,
            sheet=str(PROC_SHEET_PATH),
        ),
    log:
        log_path("processing/figures_spectra.log"),
    priority: 10
    conda:
        ENV
    shell:
        step_job("analysis.processing.steps:processing_figures_spectra")


rule processing_figures_transfer:
    input:
        proc_transfer_inputs,
    output:
        figures=[report_product(f) for f in PROC_FIGS_TRANSFER],
        svg=proc_svg(PROC_FIGS_TRANSFER),
    params:
        spec=step_spec(
            proc=PROC_FIGURE_SETTINGS["transfer"],
            selection=PROC_SEL,
            frd_dir=str(PROC_OUT / "frd"),
        ),
    log:
        log_path("processing/figures_transfer.log"),
    benchmark:
        log_path("processing/benchmarks/figures_transfer.tsv")
    priority: 10
    conda:
        ENV
    shell:
        step_job("analysis.processing.steps:processing_figures_transfer")


rule processing_figures_stall:
    input:
        # the stall runs' processed files and the steady runs' interims, through their batch summaries
        batches=proc_selected_batches("stall_runs", "steady_runs"),
        calibration=str(PROC_OUT / "calibration.json"),
    output:
        figures=[report_product(f) for f in PROC_FIGS_STALL],
        svg=proc_svg(PROC_FIGS_STALL),
        table=report_product(report_path("tables/table_4_1_experiment.csv")),
        table_md=proc_md(report_path("tables/table_4_1_experiment.csv")),
        runs_table=STALL_POINTS_EXPERIMENT,   # per stall run (Table 5.2 simulated rig; copied to reports/tables/)
    params:
        spec=step_spec(
            reads=proc_stall_inputs,
            proc=PROC_FIGURE_SETTINGS["stall"],
            selection=PROC_SEL,
            sheet=str(PROC_SHEET_PATH),
        ),
    log:
        log_path("processing/figures_stall.log"),
    benchmark:
        log_path("processing/benchmarks/figures_stall.tsv")
    priority: 10
    conda:
        ENV
    shell:
        step_job("analysis.processing.steps:processing_figures_stall")


rule processing_figures_steady:
    input:
        proc_selected_batches("steady_runs"),  # the steady runs' interim files, through their batch summaries
    output:
        figures=[report_product(f) for f in PROC_FIGS_STEADY],
        svg=proc_svg(PROC_FIGS_STEADY),
    params:
        spec=step_spec(
            reads=proc_steady_inputs,
            proc=PROC_FIGURE_SETTINGS["steady"],
            sheet=str(PROC_SHEET_PATH),
        ),
    log:
        log_path("processing/figures_steady.log"),
    priority: 10
    conda:
        ENV
    shell:
        step_job("analysis.processing.steps:processing_figures_steady")


# the per-stall-run table, shown by the report (Table 5.2's caption names it); the copy rule: report.smk
REPORT_COPIES[report_path("tables/stall_points_experiment.csv")] = ("processing", STALL_POINTS_EXPERIMENT)


if PROC_TRUTH is not None:

    rule processing_recovery:
        input:
            calibration=str(PROC_OUT / "calibration.json"),
            frds=[proc_frd(n) for n in sorted(PROC_OPSETS)],
            batches=proc_summaries(PROC_RUNS),  # spectra, processed and interim files of every run
            truth=with_missing(SIM_SUMMARIES),  # the runs' truth files, through the simulate batch summaries
        output:
            html=report_product(report_path("processing/recovery.html")),
            json=report_product(report_path("processing/recovery.json")),
        params:
            spec=step_spec(
                spectra=[proc_spectrum(r) for r in PROC_SPECTRAL],
                processed=[proc_processed(r) for r in PROC_DYNAMIC],
                truth_dir=str(PROC_TRUTH),
                interim_dir=str(PROC_INTERIM),
                proc=PROC_RECOVERY_SETTINGS,
            ),
        log:
            log_path("processing/recovery.log"),
        priority: 10
        conda:
            ENV
        shell:
            step_job("analysis.processing.steps:processing_recovery")
