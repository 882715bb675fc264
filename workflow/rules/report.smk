# The campaign report reports/index.html: chapters, provenance, data quality, every product with its caption and the
# run list (analysis.report.index). Include this file LAST in the Snakefile: its input is FINAL_OUTPUTS as filled by
# the stages before it. `snakemake --report report.zip` lists the same products (report_product in common.smk).


# One copy rule per intermediate the report shows (REPORT_COPIES, common.smk; filled by the stages): data/ -> reports/.
for _copy, (_stage, _source) in REPORT_COPIES.items():

    rule:
        name:
            f"{_stage}_report_copy_{Path(_copy).name.replace('.', '_')}"
        input:
            _source,
        output:
            report_product(_copy),
        log:
            log_path(f"{_stage}/report_copy_{Path(_copy).name}.log"),
        localrule:
            True
        conda:
            ENV
        shell:
            "cp {input:q} {output:q} 2> {log:q}"


rule report_index:
    input:
        products=FINAL_OUTPUTS,
        catalog=sorted(str(p) for p in Path(workflow.basedir, "workflow", "report", "catalog").glob("*.yaml")),
        chapters=str(Path(workflow.basedir, "workflow", "report", "chapters.yaml")),
        run_sheet=str(CAMPAIGN.run_sheet),
    output:
        report_path("index.html"),
    params:
        spec=step_spec(
            # the folder of the output (index.html) and of the catalog files (input.catalog)
            reports_dir=str(REPORTS),
            catalog_dir=str(Path(workflow.basedir, "workflow", "report", "catalog")),
            campaign={"name": CAMPAIGN.name, "kind": CAMPAIGN.kind, "raw": str(CAMPAIGN.raw)},
            expected=[str(Path(p).relative_to(REPORTS)) for p in FINAL_OUTPUTS if Path(p).is_relative_to(REPORTS)],
            logs_dir=str(LOGS),
            config=config,
            repo=lambda wildcards: workflow.basedir,  # the checkout, for the git commit of the provenance block
        ),
    log:
        log_path("report_index.log"),
    conda:
        ENV
    shell:
        step_job("analysis.report.steps:report_index")
