# System identification (thesis App. D, E): rational fits of frequency responses, pole-zero maps (Fig. 4.22),
# the basis figures D.1/D.2 and parameter identification (table E.1, Fig. E.1). Fits run on model-generated
# responses with stated synthetic noise (the _model products, Fig. 4.22) and on every FRD of the processing
# stage (table_sysid_campaign_g11; table_E_1 / fig_E_1 from the campaign's uniform-flow set); FRD files listed
# under sysid.measured (docs/frd-format.md) are fitted as well. Included after processing.smk.


include: "sysid_common.smk"


rule sysid_bases:
    output:
        d1=report_product(report_path("figures/fig_D_1.png")),
        d1svg=report_product(report_path("figures/fig_D_1.svg")),
        d2=report_product(report_path("figures/fig_D_2.png")),
        d2svg=report_product(report_path("figures/fig_D_2.svg")),
        data=report_product(f"{SYSID_REPORT_DATA}/basis_conditioning.csv"),
    params:
        spec=step_spec(
            bases=SYSID["bases"],
        ),
    log:
        log_path("sysid/bases.log"),
    benchmark:
        f"{SYSID_BENCH}/bases.tsv"
    conda:
        ENV
    shell:
        step_job("analysis.sysid.steps:sysid_bases")


rule sysid_model_frd:
    input:
        compressor=config["model"]["compressor"],
    output:
        f"{SYSID_DATA}/synthetic/{{point}}.npz",
    params:
        spec=step_spec(
            model=SYSID_MODEL,
            synthetic=SYSID["synthetic"],
        ),
    log:
        log_path("sysid/model_frd_{point}.log"),
    benchmark:
        f"{SYSID_BENCH}/model_frd_{{point}}.tsv"
    conda:
        ENV
    shell:
        step_job("analysis.sysid.steps:sysid_model_frd")


rule sysid_fit:
    input:
        f"{SYSID_DATA}/synthetic/{{point}}.npz",
    output:
        sysid_fit_json("{point}"),
    params:
        spec=step_spec(
            fit=SYSID["fit"],
        ),
    log:
        log_path("sysid/fit_{point}.log"),
    benchmark:
        f"{SYSID_BENCH}/fit_{{point}}.tsv"
    conda:
        ENV
    shell:
        step_job("analysis.sysid.steps:sysid_fit")


rule sysid_fit_measured:
    input:
        sysid_measured_frd,
    output:
        report_product(f"{SYSID_REPORT_DATA}/measured/{{name}}.json"),
    params:
        spec=step_spec(
            fit=SYSID["fit"],
        ),
    log:
        log_path("sysid/fit_measured_{name}.log"),
    benchmark:
        f"{SYSID_BENCH}/fit_measured_{{name}}.tsv"
    conda:
        ENV
    shell:
        step_job("analysis.sysid.steps:sysid_fit")


rule sysid_fit_opset:
    input:
        frd=proc_frd("{opset}"),
        compressor=config["model"]["compressor"],
    output:
        sysid_opset_fit_json("{opset}"),
    params:
        spec=step_spec(
            fit=SYSID["fit"],
            model=SYSID_MODEL,
        ),
    log:
        log_path("sysid/opsets/{opset}.log"),
    benchmark:
        f"{SYSID_BENCH}/opsets/{{opset}}.tsv"
    priority: 20
    conda:
        ENV
    shell:
        step_job("analysis.sysid.steps:sysid_fit_opset")


rule sysid_fit_campaign:
    input:
        fits=sysid_opset_fits,
    output:
        json=SYSID_CAMPAIGN_FITS,
        csv=report_product(report_path("tables/table_sysid_campaign_g11.csv")),
        md=report_product(report_path("tables/table_sysid_campaign_g11.md")),
    params:
        spec=step_spec(),
    log:
        log_path("sysid/fit_campaign.log"),
    benchmark:
        f"{SYSID_BENCH}/fit_campaign.tsv"
    priority: 10
    conda:
        ENV
    shell:
        step_job("analysis.sysid.steps:sysid_fit_campaign")


rule sysid_pole_zero:
    input:
        frds=[f"{SYSID_DATA}/synthetic/{p}.npz" for p in SYSID_POINTS],
        fits=[sysid_fit_json(p) for p in SYSID_POINTS],
    output:
        png=report_product(report_path("figures/fig_4_22_model.png")),
        svg=report_product(report_path("figures/fig_4_22_model.svg")),
        csv=report_product(report_path("tables/table_sysid_g11_poles.csv")),
        md=report_product(report_path("tables/table_sysid_g11_poles.md")),
    params:
        spec=step_spec(
            points=SYSID_POINTS,
            figure=SYSID["figure_4_22"],
            fit=SYSID["fit"],
        ),
    log:
        log_path("sysid/pole_zero.log"),
    conda:
        ENV
    shell:
        step_job("analysis.sysid.steps:sysid_pole_zero")


if SYSID_FIG_4_22_OPSET:

    rule sysid_pole_zero_campaign:
        input:
            fits=SYSID_CAMPAIGN_FITS,
            compressor=config["model"]["compressor"],
        output:
            png=report_product(report_path("figures/fig_4_22.png")),
            svg=report_product(report_path("figures/fig_4_22.svg")),
        params:
            spec=step_spec(
                opset=SYSID_FIG_4_22_OPSET,
                figure=SYSID["figure_4_22"],
                model=SYSID_MODEL,
            ),
        log:
            log_path("sysid/pole_zero_campaign.log"),
        priority: 10
        conda:
            ENV
        shell:
            step_job("analysis.sysid.steps:sysid_pole_zero_campaign")


rule sysid_paramid_model:
    input:
        compressor=config["model"]["compressor"],
    output:
        csv=report_product(report_path("tables/table_E_1_model.csv")),
        md=report_product(report_path("tables/table_E_1_model.md")),
        png=report_product(report_path("figures/fig_E_1_model.png")),
        svg=report_product(report_path("figures/fig_E_1_model.svg")),
        data=report_product(f"{SYSID_REPORT_DATA}/paramid_model.json"),
    params:
        spec=step_spec(
            inject={"variant_compressor": "analysis.rig.variants:variant_compressor"},
            model=SYSID_MODEL,
            paramid=SYSID["paramid"],
            variant=SYSID_VARIANTS[SYSID["paramid"]["rig_variant"]],
        ),
    log:
        log_path("sysid/paramid_model.log"),
    benchmark:
        f"{SYSID_BENCH}/paramid_model.tsv"
    conda:
        ENV
    shell:
        step_job("analysis.sysid.steps:sysid_paramid_model")


if SYSID_PARAMID_OPSET:

    rule sysid_paramid:
        input:
            frd=proc_frd(SYSID_PARAMID_OPSET),
            truth=sysid_paramid_truth_batches(),  # the runs' truth files, through the simulate batch summaries
            compressor=config["model"]["compressor"],
        output:
            csv=report_product(report_path("tables/table_E_1.csv")),
            md=report_product(report_path("tables/table_E_1.md")),
            png=report_product(report_path("figures/fig_E_1.png")),
            svg=report_product(report_path("figures/fig_E_1.svg")),
            data=report_product(f"{SYSID_REPORT_DATA}/paramid.json"),
        params:
            spec=step_spec(
                reads={"frd": proc_frd(SYSID_PARAMID_OPSET), "truth": sysid_paramid_truth(),
                       "compressor": config["model"]["compressor"]},
                paramid=SYSID["paramid"],
            ),
        log:
            log_path("sysid/paramid.log"),
        benchmark:
            f"{SYSID_BENCH}/paramid.tsv"
        priority: 10
        conda:
            ENV
        shell:
            step_job("analysis.sysid.steps:sysid_paramid")


# intermediates the report shows too: copied from data/sysid/ into reports/ (report path: intermediate)
SYSID_REPORT_COPIES = {f"{SYSID_REPORT_DATA}/campaign_fits.json": SYSID_CAMPAIGN_FITS}
REPORT_COPIES.update({copy: ("sysid", source) for copy, source in SYSID_REPORT_COPIES.items()})  # rules: report.smk


FINAL_OUTPUTS += [
    report_path("figures/fig_D_1.png"),
    report_path("figures/fig_D_2.png"),
    report_path("figures/fig_4_22_model.png"),
    report_path("tables/table_sysid_g11_poles.csv"),
    report_path("tables/table_E_1_model.csv"),
    report_path("figures/fig_E_1_model.png"),
] + [f"{SYSID_REPORT_DATA}/measured/{n}.json" for n in sorted(SYSID_MEASURED)]
if SYSID_PARAMID_OPSET:
    FINAL_OUTPUTS += [report_path("tables/table_E_1.csv"), report_path("figures/fig_E_1.png")]
if SYSID["fit_processing_frds"]:
    FINAL_OUTPUTS += [report_path("tables/table_sysid_campaign_g11.csv"), *SYSID_REPORT_COPIES]
if SYSID_FIG_4_22_OPSET:
    FINAL_OUTPUTS += [report_path("figures/fig_4_22.png")]
