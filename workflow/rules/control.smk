# Control stage (thesis Chapter 5): the model's closed loop (analysis.control). Depends on the model stage's
# stall points only (not on the campaign). Products: Tables 5.1, 5.2, Figs. 5.2, 5.5; the data behind them in
# reports/data/control/ (read by people only: the stage has no intermediate; reports/ is a sink, docs/ARCHITECTURE.md).
# Two jobs, control_table_5_2 and control_products, run their steps (analysis.control.steps) through the light
# runner (step_job, common.smk).


CONTROL = config["control"]

# The settings each product reads: those of analysis.control.products.ControlSetup (CONTROL_SETUP_KEYS) and the
# product's own section (its part of control_table_5_2 or control_products).
# (the same keys as analysis.control.products.SETUP_KEYS: the LQG designs shared by Table 5.2 and Fig. 5.2 key on them)
CONTROL_SETUP_KEYS = ("rig", "max_harmonic", "extra_controllers", "loop_overrides", "layouts", "search")
CONTROL_SETTINGS = {s: {k: CONTROL[k] for k in (*CONTROL_SETUP_KEYS, *([s] if s else [])) if k in CONTROL}
                    for s in ("", "table_5_2", "root_locus", "offset_sweep", "critical_amplitude", "vane_limit")}

CONTROL_REPORT_DATA = report_path("data/control")
CONTROL_BENCH = "benchmarks/results/control"


# Table 5.2 and Fig. 5.2 in one job (analysis.control.steps.control_lqg_products; parts as model_products): both use
# the rig's LQG design for 1.9 dynamic heads, made once (issue 11). The job waits for the campaign's stall runs
# (Table 5.2's simulated-rig column).
LQG_PARTS = {
    "table_5_2": {
        "output": {"csv": report_product(report_path("tables/table_5_2.csv")),
                   "md": report_product(report_path("tables/table_5_2.md")),
                   "data": report_product(f"{CONTROL_REPORT_DATA}/table_5_2.json")},
        "params": {"control": CONTROL_SETTINGS["table_5_2"]},
    },
    "offset_sweep": {  # Fig. 5.2
        "output": {"png": report_product(report_path("figures/fig_5_2.png")),
                   "svg": report_product(report_path("figures/fig_5_2.svg")),
                   "data": report_product(f"{CONTROL_REPORT_DATA}/fig_5_2_offsets.csv")},
        "params": {"control": CONTROL_SETTINGS["offset_sweep"]},
    },
}


rule control_table_5_2:
    input:
        rig=CONTROL["rig"],
        stall_points=STALL_POINTS,
        thesis_reference=CONTROL["thesis_reference"],
        # the processing stage's detected stall point per stall run: the "simulated rig" column (an intermediate
        # under data/processing/: processing_figures_stall, processing.smk)
        rig_stall=STALL_POINTS_EXPERIMENT,
    output:
        **part_outputs(LQG_PARTS),
    params:
        spec=step_spec(
            model=MODEL_NUMERICS,
            parts=part_params(LQG_PARTS),
        ),
    log:
        log_path("control/table_5_2.log"),
    benchmark:
        f"{CONTROL_BENCH}/table_5_2.tsv"
    priority: 10
    conda:
        ENV
    shell:
        step_job("analysis.control.steps:control_lqg_products")


# Table 5.1, Fig. 5.5 and the two studies of section 5.4.1 run as one fat job, control_products (issue 11: "fewer,
# fatter jobs"; analysis.jobs.run_parts, as model_products): each alone paid the imports (~2.5 s: scipy,
# pandas, the model and the loop) again. They read only the model's stall points, so they need not wait for the
# campaign as control_table_5_2 does.
CONTROL_PARTS = {
    "table_5_1": {
        "output": {"csv": report_product(report_path("tables/table_5_1.csv")),
                   "md": report_product(report_path("tables/table_5_1.md"))},
        "params": {"control": CONTROL_SETTINGS[""]},
    },
    "root_locus": {  # Fig. 5.5
        "output": {"png": report_product(report_path("figures/fig_5_5.png")),
                   "svg": report_product(report_path("figures/fig_5_5.svg")),
                   "data": report_product(f"{CONTROL_REPORT_DATA}/fig_5_5_root_locus.csv")},
        "params": {"control": CONTROL_SETTINGS["root_locus"]},
    },
    "critical_amplitude": {  # section 5.4.1 (a)
        "output": {"csv": report_product(report_path("tables/control_critical_amplitude.csv")),
                   "md": report_product(report_path("tables/control_critical_amplitude.md"))},
        "params": {"control": CONTROL_SETTINGS["critical_amplitude"]},
    },
    "vane_limit": {  # section 5.4.1 (b)
        "output": {"csv": report_product(report_path("tables/control_vane_limit.csv")),
                   "md": report_product(report_path("tables/control_vane_limit.md"))},
        "params": {"control": CONTROL_SETTINGS["vane_limit"]},
    },
}


rule control_products:
    input:
        rig=CONTROL["rig"],
        stall_points=STALL_POINTS,
        thesis_reference=CONTROL["thesis_reference"],
    output:
        **part_outputs(CONTROL_PARTS),
    params:
        spec=step_spec(
            model=MODEL_NUMERICS,
            parts=part_params(CONTROL_PARTS),
        ),
    log:
        log_path("control/products.log"),
    benchmark:
        f"{CONTROL_BENCH}/products.tsv"
    # before the short synthetic-sysid fits (common.smk): the last gap of a run is then a short job's
    priority: 5
    conda:
        ENV
    shell:
        step_job("analysis.control.steps:control_products")


CONTROL_FIGURE_IDS = ["fig_5_2", "fig_5_5"]
CONTROL_TABLE_IDS = ["table_5_1", "table_5_2", "control_critical_amplitude", "control_vane_limit"]
FINAL_OUTPUTS.extend(report_path(f"figures/{f}.{ext}") for f in CONTROL_FIGURE_IDS for ext in ("png", "svg"))
FINAL_OUTPUTS.extend(report_path(f"tables/{t}.{ext}") for t in CONTROL_TABLE_IDS for ext in ("csv", "md"))
