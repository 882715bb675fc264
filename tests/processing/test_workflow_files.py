"""Static checks of the processing stage's workflow files (catalog, schema, rules) — no workflow run."""

from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[2]


def test_catalog_parses_and_lists_the_rule_outputs():
    entries = yaml.safe_load((REPO / "workflow/report/catalog/processing.yaml").read_text())
    ids = [e["id"] for e in entries]
    assert len(ids) == len(set(ids))
    smk = (REPO / "workflow/rules/processing.smk").read_text()
    for e in entries:
        for f in e["files"]:
            stem = Path(f).stem
            assert stem.replace("fig_", "", 1) in smk, f


def test_config_section_validates_against_schema():
    import jsonschema

    cfg = yaml.safe_load((REPO / "config/config.yaml").read_text())["processing"]
    schema = yaml.safe_load((REPO / "workflow/schemas/processing.schema.yaml").read_text())
    jsonschema.validate(cfg, schema)
