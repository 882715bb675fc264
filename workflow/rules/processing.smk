# Measurement processing (thesis Chapter 4, §5.3, App. C): raw rig logs -> interim HDF5 -> calibrated
# harmonics -> spectra and transfer functions -> figures with the model beside them, and one report per run.
# Rules run over the campaign's run sheet, read here at parse time (pandas, cheap). All science lives in
# analysis.processing; the scripts are thin.
import pandas as pd

from analysis.processing.campaign import figure_selection, opsets


validate(config["processing"], "../schemas/processing.schema.yaml")

PROC = config["processing"]
PROC_SIM = config.get("simulation", {})
# the campaign processed is the simulation's (``--config simulation='{campaign: ci}'``) unless set here
PROC_CAMPAIGN = PROC.get("campaign") or PROC_SIM.get("campaign", "ci")
PROC_RAW = Path(PROC.get("raw_dir") or PROC_SIM.get("raw_dir", "data/raw")) / PROC_CAMPAIGN
PROC_INTERIM = Path(PROC.get("interim_dir", "data/interim")) / PROC_CAMPAIGN
PROC_OUT = Path(PROC.get("processed_dir", "data/processed")) / PROC_CAMPAIGN
PROC_TRUTH = Path(PROC.get("truth_dir") or PROC_SIM.get("truth_dir", "data/truth")) / PROC_CAMPAIGN
# the committed run sheet of the campaign (identical to the simulated data/raw/<campaign>/runs.tsv)
PROC_SHEET_TEMPLATE = PROC.get("run_sheet") or str(Path(PROC_SIM.get("campaigns_dir", "config/campaigns"), "{campaign}.tsv"))
PROC_SHEET_PATH = Path(PROC_SHEET_TEMPLATE.format(campaign=PROC_CAMPAIGN))


def _proc_sheet():
    """The run sheet (empty if the campaign has not been simulated/recorded yet)."""
    if not PROC_SHEET_PATH.exists():
        return pd.DataFrame(columns=["run_id", "kind", "distortion", "controller", "mean_flow", "flow_label"])
    return pd.read_csv(PROC_SHEET_PATH, sep="\t", comment="#", dtype={"run_id": str}, keep_default_na=False,
                       na_values=["NaN", "nan", ""])


PROC_SHEET = _proc_sheet()
PROC_RUNS = [str(r) for r in PROC_SHEET["run_id"]]
PROC_KIND = dict(zip(PROC_RUNS, PROC_SHEET["kind"]))
PROC_OPSETS = opsets(PROC_SHEET) if len(PROC_SHEET) else {}
PROC_SEL = figure_selection(PROC_SHEET, PROC.get("main_distortion", "d19")) if len(PROC_SHEET) else {}
PROC_DYNAMIC = [r for r in PROC_RUNS if PROC_KIND[r] in ("noise", "stall", "forced")]
PROC_SPECTRAL = [r for r in PROC_RUNS if PROC_KIND[r] in ("noise", "stall")]


def proc_interim(run):
    return str(PROC_INTERIM / f"{run}.h5")


def proc_processed(run):
    return str(PROC_OUT / "runs" / f"{run}.h5")


def proc_spectrum(run):
    return str(PROC_OUT / "spectra" / f"{run}.npz")


def proc_frd(opset):
    return str(PROC_OUT / "frd" / f"{opset}.npz")


def proc_calibration_inputs(wildcards):
    return [proc_interim(r) for r in PROC_SEL.get("calibration_runs", [])]


def proc_opset_runs(wildcards):
    return [proc_processed(r) for r in PROC_OPSETS[wildcards.opset]]


def proc_spectra_inputs(wildcards):
    keys = ("psd_distorted", "psd_uniform", "psd_df", "psd_hf")
    return {k: proc_spectrum(PROC_SEL[k]) for k in keys if PROC_SEL.get(k)}


def proc_transfer_inputs(wildcards):
    names = set(PROC_SEL.get("tf_operating_points", []) + PROC_SEL.get("tf_closed_loop", []))
    names |= {PROC_SEL[k] for k in ("tf_main", "tf_uniform", "tf_uniform_overlay") if PROC_SEL.get(k)}
    return sorted(proc_frd(n) for n in names)


def proc_stall_inputs(wildcards):
    return [proc_processed(r) for r in PROC_SEL.get("stall_runs", [])]


def proc_steady_inputs(wildcards):
    return [proc_interim(r) for r in PROC_SEL.get("steady_runs", [])]


def proc_run_report_inputs(wildcards):
    run = wildcards.run_id
    inputs = {"interim": proc_interim(run), "calibration": str(PROC_OUT / "calibration.json")}
    if PROC_KIND.get(run) in ("noise", "stall", "forced"):
        inputs["processed"] = proc_processed(run)
    if PROC_KIND.get(run) in ("noise", "stall"):
        inputs["spectrum"] = proc_spectrum(run)
    return inputs


def proc_raw_inputs(wildcards):
    return str(PROC_RAW / wildcards.run / "manifest.yaml")


def proc_run_dir(wildcards):
    return str(PROC_RAW / wildcards.run)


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
                          report_path("tables/snr_harmonics.csv"),
                          report_path("processing/recovery.html")])
    FINAL_OUTPUTS.extend(report_path(f"runs/{r}/report.html") for r in PROC_RUNS)


rule processing_ingest:
    input:
        manifest=proc_raw_inputs,
    output:
        str(PROC_INTERIM / "{run}.h5"),
    params:
        run_dir=proc_run_dir,
    log:
        log_path("processing/ingest_{run}.log"),
    benchmark:
        log_path("processing/benchmarks/ingest_{run}.tsv")
    conda:
        ENV
    script:
        "../scripts/processing_ingest.py"


rule processing_calibration:
    input:
        proc_calibration_inputs,
    output:
        calibration=str(PROC_OUT / "calibration.json"),
        figure=report_path("figures/fig_2_5.png"),
        table=report_path("tables/hotwire_calibration.csv"),
    params:
        proc=PROC,
    log:
        log_path("processing/calibration.log"),
    benchmark:
        log_path("processing/benchmarks/calibration.tsv")
    conda:
        ENV
    script:
        "../scripts/processing_calibration.py"


rule processing_run:
    input:
        interim=str(PROC_INTERIM / "{run}.h5"),
        calibration=str(PROC_OUT / "calibration.json"),
    output:
        str(PROC_OUT / "runs" / "{run}.h5"),
    params:
        proc=PROC,
    log:
        log_path("processing/run_{run}.log"),
    benchmark:
        log_path("processing/benchmarks/run_{run}.tsv")
    conda:
        ENV
    script:
        "../scripts/processing_run.py"


rule processing_spectra:
    input:
        str(PROC_OUT / "runs" / "{run}.h5"),
    output:
        str(PROC_OUT / "spectra" / "{run}.npz"),
    params:
        proc=PROC,
    log:
        log_path("processing/spectra_{run}.log"),
    conda:
        ENV
    script:
        "../scripts/processing_spectra.py"


rule processing_transfer:
    input:
        proc_opset_runs,
    output:
        str(PROC_OUT / "frd" / "{opset}.npz"),
    params:
        proc=PROC,
        sheet=str(PROC_SHEET_PATH),
    log:
        log_path("processing/transfer_{opset}.log"),
    benchmark:
        log_path("processing/benchmarks/transfer_{opset}.tsv")
    conda:
        ENV
    script:
        "../scripts/processing_transfer.py"


rule processing_figures_spectra:
    input:
        unpack(proc_spectra_inputs),
    output:
        figures=PROC_FIGS_SPECTRA,
        snr=report_path("tables/snr_harmonics.csv"),
    params:
        proc=PROC,
        selection=PROC_SEL,
        sheet=str(PROC_SHEET_PATH),
    log:
        log_path("processing/figures_spectra.log"),
    conda:
        ENV
    script:
        "../scripts/processing_figures_spectra.py"


rule processing_figures_transfer:
    input:
        proc_transfer_inputs,
    output:
        PROC_FIGS_TRANSFER,
    params:
        proc=PROC,
        selection=PROC_SEL,
        frd_dir=str(PROC_OUT / "frd"),
    log:
        log_path("processing/figures_transfer.log"),
    benchmark:
        log_path("processing/benchmarks/figures_transfer.tsv")
    conda:
        ENV
    script:
        "../scripts/processing_figures_transfer.py"


rule processing_figures_stall:
    input:
        stall=proc_stall_inputs,
        steady=proc_steady_inputs,
        calibration=str(PROC_OUT / "calibration.json"),
    output:
        figures=PROC_FIGS_STALL,
        table=report_path("tables/table_4_1_experiment.csv"),
    params:
        proc=PROC,
        selection=PROC_SEL,
        sheet=str(PROC_SHEET_PATH),
    log:
        log_path("processing/figures_stall.log"),
    benchmark:
        log_path("processing/benchmarks/figures_stall.tsv")
    conda:
        ENV
    script:
        "../scripts/processing_figures_stall.py"


rule processing_figures_steady:
    input:
        proc_steady_inputs,
    output:
        PROC_FIGS_STEADY,
    params:
        proc=PROC,
        sheet=str(PROC_SHEET_PATH),
    log:
        log_path("processing/figures_steady.log"),
    conda:
        ENV
    script:
        "../scripts/processing_figures_steady.py"


rule processing_run_report:
    input:
        unpack(proc_run_report_inputs),
    output:
        report_path("runs/{run_id}/report.html"),
    params:
        proc=PROC,
    log:
        log_path("processing/report_{run_id}.log"),
    conda:
        ENV
    script:
        "../scripts/processing_run_report.py"


rule processing_recovery:
    input:
        calibration=str(PROC_OUT / "calibration.json"),
        frds=[proc_frd(n) for n in sorted(PROC_OPSETS)],
        spectra=[proc_spectrum(r) for r in PROC_SPECTRAL],
        processed=[proc_processed(r) for r in PROC_DYNAMIC],
        truth=[str(PROC_TRUTH / r / "truth.h5") for r in PROC_RUNS],
        interim=[proc_interim(r) for r in PROC_DYNAMIC],
    output:
        html=report_path("processing/recovery.html"),
        json=report_path("processing/recovery.json"),
    params:
        proc=PROC,
    log:
        log_path("processing/recovery.log"),
    conda:
        ENV
    script:
        "../scripts/processing_recovery.py"
