# Processing stage: run-sheet reading, paths and input functions (kept apart from the rules; lint).
from analysis.processing.campaign import figure_selection, opsets
from analysis.rigdata.formats import read_run_sheet


validate(config["processing"], "../schemas/processing.schema.yaml")

PROC = config["processing"]
# the campaign processed (common.smk): a recorded campaign's folder, or the simulator's tree of a simulated one
PROC_CAMPAIGN = CAMPAIGN.name
PROC_RAW = CAMPAIGN.raw
PROC_INTERIM = Path(PROC.get("interim_dir", "data/interim")) / PROC_CAMPAIGN
PROC_OUT = Path(PROC.get("processed_dir", "data/processed")) / PROC_CAMPAIGN
PROC_TRUTH = CAMPAIGN.truth  # None for a recorded campaign: no ground truth, no recovery report
# the run sheet, read and validated by the project's reader (errors name the file, column and run);
# simulated: the committed sheet (identical to <raw>/runs.tsv), recorded: <campaign>/runs.tsv
PROC_SHEET_PATH = CAMPAIGN.run_sheet
PROC_SHEET = read_run_sheet(PROC_SHEET_PATH)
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
