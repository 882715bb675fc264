# The report index: every final product listed by thesis number with its caption.
# Include this file LAST in the Snakefile: its input is FINAL_OUTPUTS as filled by the stages before it.


rule report_index:
    input:
        products=FINAL_OUTPUTS,
        catalog=sorted(str(p) for p in Path(workflow.basedir, "workflow", "report", "catalog").glob("*.yaml")),
    output:
        report_path("index.html"),
    params:
        reports_dir=parent_of_output,
        catalog_dir=parent_of_catalog,
        campaign={"name": CAMPAIGN.name, "kind": CAMPAIGN.kind, "raw": str(CAMPAIGN.raw)},
        expected=[str(Path(p).relative_to(REPORTS)) for p in FINAL_OUTPUTS if Path(p).is_relative_to(REPORTS)],
    log:
        log_path("report_index.log"),
    conda:
        ENV
    script:
        "../scripts/report_index.py"
