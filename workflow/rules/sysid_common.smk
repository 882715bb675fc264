# System identification stage: config, paths and input functions (kept apart from the rules; lint).

validate(config["sysid"], "../schemas/sysid.schema.yaml")

SYSID = config["sysid"]
SYSID_DATA = "data/sysid"
SYSID_BENCH = "benchmarks/results/sysid"
SYSID_POINTS = sorted(SYSID["synthetic"]["points"])
SYSID_MEASURED = SYSID.get("measured", {}) or {}
# numerical model settings of the model stage (read-only use of config["model"])
SYSID_MODEL = {k: v for k, v in config["model"].items() if k not in ("figures", "thesis_reference")}


def sysid_fit_json(point):
    return report_path(f"{SYSID_DATA}/fits/{point}.json")


def sysid_measured_frd(wildcards):
    return SYSID_MEASURED[wildcards.name]


def sysid_processing_frds(wildcards):
    """FRD files of the processing stage (processing.smk, included later; resolved at DAG time)."""
    opsets = globals().get("PROC_OPSETS", {})
    frd = globals().get("proc_frd")
    return sorted(frd(o) for o in opsets) if frd else []
