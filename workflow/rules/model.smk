# Model stage (thesis Chapter 3): figures and tables computed from the extended Hynes-Greitzer model alone.
# Parse step: config only (no model solves). Each figure is its own job so that -j N runs them in parallel;
# the stall points are computed once (model_stall_points) and read by the neutral-stability figures.
# Paths: reports/ is a sink (docs/ARCHITECTURE.md). A file that a later rule reads is an intermediate under
# data/model/ (data_path); figures, tables and the CSVs behind figures go to reports/ (report_path); an intermediate
# that the report shows too is copied into reports/ by its own model_report_copy_* rule (MODEL_REPORT_COPIES, report.smk), so
# that the reports folder stays self-contained and no rule reads it.


MODEL = config["model"]
MODEL_FIGS = MODEL["figures"]
# numerical settings only (the figure settings go to each rule separately, so that changing one figure's
# settings does not re-run the others)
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


rule model_characteristics:
    input:
        compressor=MODEL["compressor"],
    output:
        png=report_product(report_path("figures/fig_3_2.png")),
        svg=report_product(report_path("figures/fig_3_2.svg")),
    params:
        spec=step_spec(
            figure=MODEL_FIGS["characteristics"],
        ),
    log:
        log_path("model/fig_3_2.log"),
    conda:
        ENV
    shell:
        step_job("analysis.model.steps:model_characteristics")


rule model_table_3_2:
    input:
        compressor=MODEL["compressor"],
    output:
        csv=report_product(report_path("tables/table_3_2.csv")),
        md=report_product(report_path("tables/table_3_2.md")),
    params:
        spec=step_spec(),
    log:
        log_path("model/table_3_2.log"),
    conda:
        ENV
    shell:
        step_job("analysis.model.steps:model_table_3_2")


rule model_table_4_1:
    input:
        stall_points=STALL_POINTS,
        thesis_reference=MODEL["thesis_reference"],
    output:
        csv=report_product(report_path("tables/table_4_1.csv")),
        md=report_product(report_path("tables/table_4_1.md")),
    params:
        spec=step_spec(
            reference=MODEL_FIGS["speed_lines"]["reference"],
        ),
    log:
        log_path("model/table_4_1.log"),
    conda:
        ENV
    shell:
        step_job("analysis.model.steps:model_table_4_1")


rule model_eigenvalue_map:
    input:
        compressor=MODEL["compressor"],
        stall_points=STALL_POINTS,
    output:
        fig_3_3=report_product(report_path("figures/fig_3_3.png")),
        fig_3_3_svg=report_product(report_path("figures/fig_3_3.svg")),
        fig_4_9=report_product(report_path("figures/fig_4_9.png")),
        fig_4_9_svg=report_product(report_path("figures/fig_4_9.svg")),
    params:
        spec=step_spec(
            model=MODEL_NUMERICS,
            figure=MODEL_FIGS["eigenvalue_map"],
        ),
    log:
        log_path("model/fig_3_3.log"),
    conda:
        ENV
    shell:
        step_job("analysis.model.steps:model_eigenvalue_map")


# Figs. 3.4-3.6 in one job: each figure alone paid the imports and matplotlib's first-drawing set-up (fonts,
# mathtext) again, about as much CPU as its model solve and drawing (issue 11)
MODE_SHAPE_FIGS = list(MODEL_FIGS["mode_shapes"])


rule model_mode_shapes:
    input:
        compressor=MODEL["compressor"],
        stall_points=STALL_POINTS,
    output:
        **{fig: report_product(report_path(f"figures/{fig}.png")) for fig in MODE_SHAPE_FIGS},
        **{f"{fig}_svg": report_product(report_path(f"figures/{fig}.svg")) for fig in MODE_SHAPE_FIGS},
        **{f"{fig}_content": report_product(f"{MODEL_REPORT_DATA}/{fig}_harmonic_content.csv") for fig in MODE_SHAPE_FIGS},
    params:
        spec=step_spec(
            model=MODEL_NUMERICS,
            distortions=MODEL_FIGS["mode_shapes"],
            modes=MODEL_FIGS["mode_shape_modes"],
            harmonics=MODEL_FIGS["mode_shape_harmonics"],
        ),
    log:
        log_path("model/mode_shapes.log"),
    conda:
        ENV
    shell:
        step_job("analysis.model.steps:model_mode_shapes")


rule model_extent_sweep:
    input:
        compressor=MODEL["compressor"],
    output:
        png=report_product(report_path("figures/fig_3_7.png")),
        svg=report_product(report_path("figures/fig_3_7.svg")),
        data=report_product(f"{MODEL_REPORT_DATA}/fig_3_7_extent_sweep.csv"),
        summary=f"{MODEL_DATA}/fig_3_7_summary.json",
    params:
        spec=step_spec(
            model=MODEL_NUMERICS,
            figure=MODEL_FIGS["extent_sweep"],
        ),
    log:
        log_path("model/fig_3_7.log"),
    benchmark:
        f"{MODEL_BENCH}/extent_sweep.tsv"
    conda:
        ENV
    shell:
        step_job("analysis.model.steps:model_extent_sweep")


rule model_zero_sweep:
    input:
        compressor=MODEL["compressor"],
        stall_points=STALL_POINTS,
    output:
        png=report_product(report_path("figures/fig_3_8.png")),
        svg=report_product(report_path("figures/fig_3_8.svg")),
        data=f"{MODEL_DATA}/fig_3_8_zero_sweep.csv",
    params:
        spec=step_spec(
            model=MODEL_NUMERICS,
            figure=MODEL_FIGS["zero_sweep"],
            distortions=MODEL_FIGS["zero_sweep_distortions"],
        ),
    log:
        log_path("model/fig_3_8.log"),
    benchmark:
        f"{MODEL_BENCH}/zero_sweep.tsv"
    conda:
        ENV
    shell:
        step_job("analysis.model.steps:model_zero_sweep")


rule model_travelling_wave:
    input:
        compressor=MODEL["compressor"],
        stall_points=STALL_POINTS,
    output:
        fig_4_10=report_product(report_path("figures/fig_4_10.png")),
        fig_4_10_svg=report_product(report_path("figures/fig_4_10.svg")),
        fig_4_11=report_product(report_path("figures/fig_4_11.png")),
        fig_4_11_svg=report_product(report_path("figures/fig_4_11.svg")),
    params:
        spec=step_spec(
            model=MODEL_NUMERICS,
            figure=MODEL_FIGS["travelling_wave"],
        ),
    log:
        log_path("model/fig_4_10.log"),
    conda:
        ENV
    shell:
        step_job("analysis.model.steps:model_travelling_wave")


rule model_pole_zero:
    input:
        compressor=MODEL["compressor"],
        stall_points=STALL_POINTS,
    output:
        png=report_product(report_path("figures/fig_5_1.png")),
        svg=report_product(report_path("figures/fig_5_1.svg")),
        data=f"{MODEL_DATA}/fig_5_1_poles_zeros.csv",
    params:
        spec=step_spec(
            model=MODEL_NUMERICS,
            figure=MODEL_FIGS["pole_zero"],
            offset=MODEL_FIGS["pole_zero_offset"],
        ),
    log:
        log_path("model/fig_5_1.log"),
    conda:
        ENV
    shell:
        step_job("analysis.model.steps:model_pole_zero")


rule model_speed_lines:
    input:
        compressor=MODEL["compressor"],
    output:
        **{fig: report_product(report_path(f"figures/{fig}.png")) for fig in MODEL_FIGS["speed_lines"]["figures"]},
        **{f"{fig}_svg": report_product(report_path(f"figures/{fig}.svg")) for fig in MODEL_FIGS["speed_lines"]["figures"]},
        loss=f"{MODEL_DATA}/peak_pressure_loss.csv",
        loss_md=f"{MODEL_DATA}/peak_pressure_loss.md",
        data=report_product(f"{MODEL_REPORT_DATA}/speed_lines.csv"),
    params:
        spec=step_spec(
            model=MODEL_NUMERICS,
            figure=MODEL_FIGS["speed_lines"],
        ),
    log:
        log_path("model/speed_lines.log"),
    benchmark:
        f"{MODEL_BENCH}/speed_lines.tsv"
    conda:
        ENV
    shell:
        step_job("analysis.model.steps:model_speed_lines")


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


rule model_interpretation_choices:
    input:
        compressor=MODEL["compressor"],
    output:
        csv=report_product(report_path("tables/model_interpretation_choices.csv")),
        md=report_product(report_path("tables/model_interpretation_choices.md")),
    params:
        spec=step_spec(
            model=MODEL_NUMERICS,
        ),
    log:
        log_path("model/interpretation_choices.log"),
    benchmark:
        f"{MODEL_BENCH}/interpretation_choices.tsv"
    conda:
        ENV
    shell:
        step_job("analysis.model.steps:model_choices")


rule model_harmonic_convergence:
    input:
        compressor=MODEL["compressor"],
    output:
        csv=report_product(report_path("tables/model_harmonic_convergence.csv")),
        md=report_product(report_path("tables/model_harmonic_convergence.md")),
    params:
        spec=step_spec(
            model=MODEL_NUMERICS,
            convergence=MODEL_FIGS["convergence"],
        ),
    log:
        log_path("model/harmonic_convergence.log"),
    benchmark:
        f"{MODEL_BENCH}/harmonic_convergence.tsv"
    conda:
        ENV
    shell:
        step_job("analysis.model.steps:model_convergence")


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
