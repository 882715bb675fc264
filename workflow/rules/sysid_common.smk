# System identification stage: config, paths and input functions (kept apart from the rules; lint).


SYSID = config["sysid"]
# reports/ is a sink (docs/ARCHITECTURE.md): the files a later rule reads (synthetic FRDs, their fits, the campaign
# fits) live under data/sysid/; the report's data (basis conditioning, App. E results, fits of sysid.measured) under
# reports/data/sysid/; an intermediate the report shows too is copied there (SYSID_REPORT_COPIES, sysid.smk)
SYSID_DATA = data_path("sysid")
SYSID_REPORT_DATA = report_path("data/sysid")
SYSID_CAMPAIGN_FITS = f"{SYSID_DATA}/campaign_fits.json"   # gathered from data/sysid/opsets/; read by sysid_pole_zero_campaign
SYSID_BENCH = "benchmarks/results/sysid"
SYSID_POINTS = sorted(SYSID["synthetic"]["points"])
SYSID_MEASURED = SYSID["measured"]
SYSID_VARIANTS = config["simulation"]["rig_variants"]  # validated (and defaulted) by simulate_common.smk
if SYSID["paramid"]["rig_variant"] not in SYSID_VARIANTS:
    raise ValueError(f"sysid.paramid.rig_variant: {SYSID['paramid']['rig_variant']!r} is not a key of "
                     f"simulation.rig_variants (known: {sorted(SYSID_VARIANTS)})")
# App. E on the campaign: the uniform-flow opset of the processing stage (processing.smk is included first)
SYSID_PARAMID_OPSET = SYSID["paramid"]["opset"] if SYSID["paramid"]["opset"] in PROC_OPSETS else None
# Fig. 4.22 from the campaign: the main open-loop set nearest phi = 0.5 (as Figs 4.18-4.21)
SYSID_FIG_4_22_OPSET = PROC_SEL.get("tf_main") if SYSID["fit_processing_frds"] else None
# numerical model settings of the model stage (read-only use of config["model"])
SYSID_MODEL = {k: v for k, v in config["model"].items() if k not in ("figures", "thesis_reference")}


def sysid_fit_json(point):
    return f"{SYSID_DATA}/fits/{point}.json"


def sysid_measured_frd(wildcards):
    return SYSID_MEASURED[wildcards.name]


def sysid_opset_fit_json(opset):
    """Fit of one FRD of the processing stage (rule sysid_fit_opset), gathered by sysid_fit_campaign."""
    return f"{SYSID_DATA}/opsets/{opset}.json"


def sysid_opset_fits(wildcards):
    """The per-set fits of every FRD of the processing stage (processing.smk), in the order of the FRD paths."""
    return [sysid_opset_fit_json(o) for o in sorted(PROC_OPSETS, key=proc_frd)]


def sysid_paramid_truth():
    """Ground-truth files of the App. E opset's runs (compared with in table_E_1, never fitted); none for a
    recorded campaign (table E.1 then has no truth column)."""
    if PROC_TRUTH is None:
        return []
    return [str(PROC_TRUTH / r / "truth.h5") for r in PROC_OPSETS[SYSID_PARAMID_OPSET]]


def sysid_paramid_truth_batches():
    """The simulate batch summaries covering those truth files (what Snakemake tracks)."""
    return sim_summaries(PROC_OPSETS[SYSID_PARAMID_OPSET]) if PROC_TRUTH is not None else []
