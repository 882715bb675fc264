# Control stage (thesis Chapter 5): the model's closed loop (analysis.control). Depends on the model stage's
# stall points only (not on the campaign). Products: Tables 5.1, 5.2, Figs. 5.2, 5.5; the data behind them in
# reports/data/control/ (read by people only: the stage has no intermediate; reports/ is a sink, docs/ARCHITECTURE.md).
# Each rule runs its step analysis.control.steps:control_<name> through the light runner (step_job, common.smk).


CONTROL = config["control"]

# The settings each rule reads: those of analysis.control.products.ControlSetup (CONTROL_SETUP_KEYS) and the rule's
# own section (so that editing one product's section re-runs only its rule).
CONTROL_SETUP_KEYS = ("rig", "max_harmonic", "extra_controllers", "loop_overrides", "layouts", "search")
CONTROL_SETTINGS = {s: {k: CONTROL[k] for k in (*CONTROL_SETUP_KEYS, *([s] if s else [])) if k in CONTROL}
                    for s in ("", "table_5_2", "root_locus", "offset_sweep", "critical_amplitude", "vane_limit")}

CONTROL_REPORT_DATA = report_path("data/control")
CONTROL_BENCH = "benchmarks/results/control"


rule control_table_5_1:
    input:
        rig=CONTROL["rig"],
    output:
        csv=report_product(report_path("tables/table_5_1.csv")),
        md=report_product(report_path("tables/table_5_1.md")),
    params:
        spec=step_spec(
            control=CONTROL_SETTINGS[""],
            model=MODEL_NUMERICS,
        ),
    log:
        log_path("control/table_5_1.log"),
    conda:
        ENV
    shell:
        step_job("analysis.control.steps:control_table_5_1")


rule control_table_5_2:
    input:
        rig=CONTROL["rig"],
        stall_points=STALL_POINTS,
        thesis_reference=CONTROL["thesis_reference"],
        # the processing stage's detected stall point per stall run: the "simulated rig" column (an intermediate
        # under data/processing/: processing_figures_stall, processing.smk)
        rig_stall=STALL_POINTS_EXPERIMENT,
    output:
        csv=report_product(report_path("tables/table_5_2.csv")),
        md=report_product(report_path("tables/table_5_2.md")),
        data=report_product(f"{CONTROL_REPORT_DATA}/table_5_2.json"),
    params:
        spec=step_spec(
            control=CONTROL_SETTINGS["table_5_2"],
            model=MODEL_NUMERICS,
        ),
    log:
        log_path("control/table_5_2.log"),
    benchmark:
        f"{CONTROL_BENCH}/table_5_2.tsv"
    priority: 10
    conda:
        ENV
    shell:
        step_job("analysis.control.steps:control_table_5_2")


rule control_root_locus:
    input:
        rig=CONTROL["rig"],
        stall_points=STALL_POINTS,
    output:
        png=report_product(report_path("figures/fig_5_5.png")),
        svg=report_product(report_path("figures/fig_5_5.svg")),
        data=report_product(f"{CONTROL_REPORT_DATA}/fig_5_5_root_locus.csv"),
    params:
        spec=step_spec(
            control=CONTROL_SETTINGS["root_locus"],
            model=MODEL_NUMERICS,
        ),
    log:
        log_path("control/fig_5_5.log"),
    conda:
        ENV
    shell:
        step_job("analysis.control.steps:control_root_locus")


rule control_offset_sweep:
    input:
        rig=CONTROL["rig"],
        stall_points=STALL_POINTS,
    output:
        png=report_product(report_path("figures/fig_5_2.png")),
        svg=report_product(report_path("figures/fig_5_2.svg")),
        data=report_product(f"{CONTROL_REPORT_DATA}/fig_5_2_offsets.csv"),
    params:
        spec=step_spec(
            control=CONTROL_SETTINGS["offset_sweep"],
            model=MODEL_NUMERICS,
        ),
    log:
        log_path("control/fig_5_2.log"),
    benchmark:
        f"{CONTROL_BENCH}/fig_5_2.tsv"
    conda:
        ENV
    shell:
        step_job("analysis.control.steps:control_offset_sweep")


rule control_critical_amplitude:
    input:
        stall_points=STALL_POINTS,
        thesis_reference=CONTROL["thesis_reference"],
    output:
        csv=report_product(report_path("tables/control_critical_amplitude.csv")),
        md=report_product(report_path("tables/control_critical_amplitude.md")),
    params:
        spec=step_spec(
            control=CONTROL_SETTINGS["critical_amplitude"],
            model=MODEL_NUMERICS,
        ),
    log:
        log_path("control/critical_amplitude.log"),
    benchmark:
        f"{CONTROL_BENCH}/critical_amplitude.tsv"
    conda:
        ENV
    shell:
        step_job("analysis.control.steps:control_critical_amplitude")


rule control_vane_limit:
    input:
        stall_points=STALL_POINTS,
    output:
        csv=report_product(report_path("tables/control_vane_limit.csv")),
        md=report_product(report_path("tables/control_vane_limit.md")),
    params:
        spec=step_spec(
            control=CONTROL_SETTINGS["vane_limit"],
            model=MODEL_NUMERICS,
        ),
    log:
        log_path("control/vane_limit.log"),
    benchmark:
        f"{CONTROL_BENCH}/vane_limit.tsv"
    conda:
        ENV
    shell:
        step_job("analysis.control.steps:control_vane_limit")


CONTROL_FIGURE_IDS = ["fig_5_2", "fig_5_5"]
CONTROL_TABLE_IDS = ["table_5_1", "table_5_2", "control_critical_amplitude", "control_vane_limit"]
FINAL_OUTPUTS.extend(report_path(f"figures/{f}.{ext}") for f in CONTROL_FIGURE_IDS for ext in ("png", "svg"))
FINAL_OUTPUTS.extend(report_path(f"tables/{t}.{ext}") for t in CONTROL_TABLE_IDS for ext in ("csv", "md"))
