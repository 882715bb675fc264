# Model stage (thesis Chapter 3): figures and tables computed from the extended Hynes-Greitzer model alone.
# Parse step: config only (no model solves). Three jobs: the stall points, computed once (model_stall_points) and
# read by the neutral-stability figures and Chapter 5; all figures and tables (model_products); the comparison with
# the thesis's numbers (model_thesis_comparison).
# Paths: reports/ is a sink (docs/ARCHITECTURE.md). A file that a later rule reads is an intermediate under
# data/model/ (data_path); figures, tables and the CSVs behind figures go to reports/ (report_path); an intermediate
# that the report shows too is copied into reports/ by its own model_report_copy_* rule (MODEL_REPORT_COPIES, report.smk), so
# that the reports folder stays self-contained and no rule reads it.


MODEL = config["model"]
MODEL_FIGS = MODEL["figures"]
# numerical settings only (the figure settings go to each part of model_products separately)
MODEL_NUMERICS = {k: v for k, v in MODEL.items() if k not in ("figures", "thesis_reference")}
MODEL_DATA = data_path("model")           # intermediates (read by later rules)
MODEL_REPORT_DATA = report_path("data/model")   # the data behind figures, for people only
MODEL_BENCH = "benchmarks/results/model"


STALL_POINTS = f"{MODEL_DATA}/stall_points.json"


rule model_stall_points:
    input:
        compressor=MODEL["compressor"],
    output:
        STALL_POINTS,
    params:
        spec=step_spec(
            model=MODEL_NUMERICS,
        ),
    log:
        log_path("model/stall_points.log"),
    benchmark:
        f"{MODEL_BENCH}/stall_points.tsv"
    conda:
        ENV
    shell:
        step_job("analysis.model.steps:model_stall_points")


# The figures and the tables of the model stage run as one fat job, model_products (issue 11: "fewer, fatter
# jobs"): one product per job paid the imports (~2 s: scipy, pandas, the model), matplotlib's and its first
# drawing's set-up (~1.5 s) again, more than most products' model solves and drawing. The job runs its parts' steps
# in turn (analysis.jobs.run_parts): a part's outputs are the rule's outputs named <part>__<name>, its
# settings the spec's parts.<part> (beside the shared model numerics), each part's step the one the part's own
# rule ran before. Changing one product's settings re-runs them all (~30 s).
# the outputs of a job of parts, {"<part>__<name>": path} over every part's outputs in order; the settings of each
# part ({part: {setting: value}}: the spec's `parts`); the PNG of a figure and the SVG beside it (save_figure
# writes both) as report products
part_outputs = lambda parts: {f"{part}__{name}": path for part, spec in parts.items() for name, path in spec["output"].items()}
part_params = lambda parts: {part: spec["params"] for part, spec in parts.items()}
figure_files = lambda fig: {fig: report_product(report_path(f"figures/{fig}.png")),
                            f"{fig}_svg": report_product(report_path(f"figures/{fig}.svg"))}


MODE_SHAPE_FIGS = list(MODEL_FIGS["mode_shapes"])
SPEED_LINE_FIGS = list(MODEL_FIGS["speed_lines"]["figures"])

MODEL_FIGURE_PARTS = {
    "characteristics": {  # Fig. 3.2
        "output": {"png": report_product(report_path("figures/fig_3_2.png")),
                   "svg": report_product(report_path("figures/fig_3_2.svg"))},
        "params": {"figure": MODEL_FIGS["characteristics"]},
    },
    "eigenvalue_map": {  # Figs. 3.3, 4.9
        "output": {**figure_files("fig_3_3"), **figure_files("fig_4_9")},
        "params": {"figure": MODEL_FIGS["eigenvalue_map"]},
    },
    "mode_shapes": {  # Figs. 3.4-3.6
        "output": {
            **{k: v for fig in MODE_SHAPE_FIGS for k, v in figure_files(fig).items()},
            **{f"{fig}_content": report_product(f"{MODEL_REPORT_DATA}/{fig}_harmonic_content.csv")
               for fig in MODE_SHAPE_FIGS},
        },
        "params": {"distortions": MODEL_FIGS["mode_shapes"], "modes": MODEL_FIGS["mode_shape_modes"],
                   "harmonics": MODEL_FIGS["mode_shape_harmonics"]},
    },
    "extent_sweep": {  # Fig. 3.7
        "output": {"png": report_product(report_path("figures/fig_3_7.png")),
                   "svg": report_product(report_path("figures/fig_3_7.svg")),
                   "data": report_product(f"{MODEL_REPORT_DATA}/fig_3_7_extent_sweep.csv"),
                   "summary": f"{MODEL_DATA}/fig_3_7_summary.json"},
        "params": {"figure": MODEL_FIGS["extent_sweep"]},
    },
    "zero_sweep": {  # Fig. 3.8
        "output": {"png": report_product(report_path("figures/fig_3_8.png")),
                   "svg": report_product(report_path("figures/fig_3_8.svg")),
                   "data": f"{MODEL_DATA}/fig_3_8_zero_sweep.csv"},
        "params": {"figure": MODEL_FIGS["zero_sweep"], "distortions": MODEL_FIGS["zero_sweep_distortions"]},
    },
    "travelling_wave": {  # Figs. 4.10, 4.11
        "output": {**figure_files("fig_4_10"), **figure_files("fig_4_11")},
        "params": {"figure": MODEL_FIGS["travelling_wave"]},
    },
    "pole_zero": {  # Fig. 5.1
        "output": {"png": report_product(report_path("figures/fig_5_1.png")),
                   "svg": report_product(report_path("figures/fig_5_1.svg")),
                   "data": f"{MODEL_DATA}/fig_5_1_poles_zeros.csv"},
        "params": {"figure": MODEL_FIGS["pole_zero"], "offset": MODEL_FIGS["pole_zero_offset"]},
    },
    "speed_lines": {  # Figs. 4.7, 4.8 and the loss of peak pressure rise (section 4.1.2)
        "output": {**{k: v for fig in SPEED_LINE_FIGS for k, v in figure_files(fig).items()},
                   "loss": f"{MODEL_DATA}/peak_pressure_loss.csv",
                   "loss_md": f"{MODEL_DATA}/peak_pressure_loss.md",
                   "data": report_product(f"{MODEL_REPORT_DATA}/speed_lines.csv")},
        "params": {"figure": MODEL_FIGS["speed_lines"]},
    },
}


MODEL_TABLE_PARTS = {
    "table_3_2": {  # Table 3.2
        "output": {"csv": report_product(report_path("tables/table_3_2.csv")),
                   "md": report_product(report_path("tables/table_3_2.md"))},
        "params": {},
    },
    "table_4_1": {  # Table 4.1
        "output": {"csv": report_product(report_path("tables/table_4_1.csv")),
                   "md": report_product(report_path("tables/table_4_1.md"))},
        "params": {"reference": MODEL_FIGS["speed_lines"]["reference"]},
    },
    "choices": {  # the thesis's open interpretation choices
        "output": {"csv": report_product(report_path("tables/model_interpretation_choices.csv")),
                   "md": report_product(report_path("tables/model_interpretation_choices.md"))},
        "params": {},
    },
    "convergence": {  # section 3.3.3
        "output": {"csv": report_product(report_path("tables/model_harmonic_convergence.csv")),
                   "md": report_product(report_path("tables/model_harmonic_convergence.md"))},
        "params": {"convergence": MODEL_FIGS["convergence"]},
    },
}


rule model_products:
    input:
        compressor=MODEL["compressor"],
        stall_points=STALL_POINTS,
        thesis_reference=MODEL["thesis_reference"],
    output:
        **part_outputs(MODEL_FIGURE_PARTS),
        **part_outputs(MODEL_TABLE_PARTS),
    params:
        spec=step_spec(
            model=MODEL_NUMERICS,
            parts={**part_params(MODEL_FIGURE_PARTS), **part_params(MODEL_TABLE_PARTS)},
        ),
    log:
        log_path("model/products.log"),
    benchmark:
        f"{MODEL_BENCH}/products.tsv"
    # the longest of the campaign-independent jobs first (common.smk): a short one fills the last gap, not this one
    priority: 6
    conda:
        ENV
    shell:
        step_job("analysis.model.steps:model_products")


rule model_thesis_comparison:
    input:
        thesis_reference=MODEL["thesis_reference"],
        stall_points=STALL_POINTS,
        zero_sweep=f"{MODEL_DATA}/fig_3_8_zero_sweep.csv",
        extent_sweep=f"{MODEL_DATA}/fig_3_7_summary.json",
        peak_loss=f"{MODEL_DATA}/peak_pressure_loss.csv",
        pole_zero=f"{MODEL_DATA}/fig_5_1_poles_zeros.csv",
    output:
        csv=report_product(report_path("tables/thesis_comparison.csv")),
        md=report_product(report_path("tables/thesis_comparison.md")),
    params:
        spec=step_spec(
            neutral=MODEL_FIGS["eigenvalue_map"]["distortion"],
        ),
    log:
        log_path("model/thesis_comparison.log"),
    conda:
        ENV
    shell:
        step_job("analysis.model.steps:model_thesis_comparison")


# intermediates the report shows too: copied from data/model/ into reports/ (report path: intermediate)
MODEL_REPORT_COPIES = {
    f"{MODEL_REPORT_DATA}/stall_points.json": STALL_POINTS,  # beside Table 4.1
    f"{MODEL_REPORT_DATA}/fig_3_8_zero_sweep.csv": f"{MODEL_DATA}/fig_3_8_zero_sweep.csv",
    f"{MODEL_REPORT_DATA}/fig_5_1_poles_zeros.csv": f"{MODEL_DATA}/fig_5_1_poles_zeros.csv",
    report_path("tables/peak_pressure_loss.csv"): f"{MODEL_DATA}/peak_pressure_loss.csv",
    report_path("tables/peak_pressure_loss.md"): f"{MODEL_DATA}/peak_pressure_loss.md",
}
REPORT_COPIES.update({copy: ("model", source) for copy, source in MODEL_REPORT_COPIES.items()})  # rules: report.smk


# final products: figures as PNG + SVG, tables as CSV + Markdown
MODEL_FIGURE_IDS = (
    ["fig_3_2", "fig_3_3", "fig_4_9", *MODEL_FIGS["mode_shapes"], "fig_3_7", "fig_3_8", "fig_4_10", "fig_4_11"]
    + ["fig_5_1", *MODEL_FIGS["speed_lines"]["figures"]]
)
MODEL_TABLE_IDS = ["table_3_2", "table_4_1", "peak_pressure_loss", "thesis_comparison",
                   "model_interpretation_choices", "model_harmonic_convergence"]
FINAL_OUTPUTS.extend(report_path(f"figures/{f}.{ext}") for f in MODEL_FIGURE_IDS for ext in ("png", "svg"))
FINAL_OUTPUTS.extend(report_path(f"tables/{t}.{ext}") for t in MODEL_TABLE_IDS for ext in ("csv", "md"))
FINAL_OUTPUTS.extend(c for c in MODEL_REPORT_COPIES if c not in FINAL_OUTPUTS)
