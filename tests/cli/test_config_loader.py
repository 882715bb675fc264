"""The project's YAML loader and config validation (analysis.config), and the packaged run-time files
(analysis.resources): duplicate keys, misspelt sections, file and line in every message; the package's copies
byte-identical to the repository's files."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

from analysis import resources
from analysis.config import load_config, load_yaml, validate_config

REPO = Path(__file__).resolve().parents[2]


# ---------------------------------------------------------------------------- load_yaml
def test_duplicate_key_names_file_line_and_key(tmp_path):
    p = tmp_path / "d.yaml"
    p.write_text("a: 1\nb:\n  x: 1\n  y: 2\n  x: 3\n")
    with pytest.raises(ValueError) as e:
        load_yaml(p)
    assert str(e.value) == f"{p}: line 5: duplicate key 'x' (first at line 3); each key may appear once"
    # PyYAML alone silently keeps the last value: the check is ours
    assert yaml.safe_load(p.read_text())["b"]["x"] == 3


def test_duplicate_top_level_key(tmp_path):
    p = tmp_path / "d.yaml"
    p.write_text("model: {}\nsimulation: {}\nmodel: {n_steady: 8}\n")
    with pytest.raises(ValueError, match=r"line 3: duplicate key 'model' \(first at line 1\)"):
        load_yaml(p)


def test_same_key_in_different_mappings_and_merge_keys_are_fine(tmp_path):
    p = tmp_path / "ok.yaml"
    p.write_text("a: {x: 1}\nb: {x: 2}\nbase: &b {x: 1, y: 2}\nc:\n  <<: *b\n  x: 5\n")
    assert load_yaml(p) == {"a": {"x": 1}, "b": {"x": 2}, "base": {"x": 1, "y": 2}, "c": {"x": 5, "y": 2}}


def test_invalid_yaml_gives_line_and_column(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("a: 1\nb: [1, 2\nc: 3\n")
    with pytest.raises(
        ValueError, match=rf"^{p}: line \d+, column \d+: expected a YAML file \(YAML\), found invalid YAML"
    ):
        load_yaml(p)


def test_missing_file_is_file_not_found_with_the_name(tmp_path):
    with pytest.raises(FileNotFoundError) as e:
        load_yaml(tmp_path / "nope.yaml", what="rig description")
    assert e.value.filename == str(tmp_path / "nope.yaml") and e.value.strerror == "no such rig description"


def test_rig_and_compressor_readers_refuse_duplicate_keys(tmp_path):
    from analysis.model import Compressor
    from analysis.rigdata.description import RigConfig

    for src, reader, key in (
        (REPO / "config/rigs/mit_three_stage.yaml", RigConfig.from_yaml, "hotwires"),
        (REPO / "config/compressors/mit_three_stage.yaml", Compressor.from_yaml, "geometry"),
    ):
        text = src.read_text()
        block = text[text.index(f"\n{key}:") + 1 :]
        dup = tmp_path / src.name
        dup.write_text(text + "\n" + block.split("\n")[0] + "\n")  # the section header again, at the end
        with pytest.raises(ValueError, match=rf"^{dup}: line \d+: duplicate key '{key}'"):
            reader(dup)


# ---------------------------------------------------------------------------- validate_config
def test_repository_config_validates():
    cfg = load_config(REPO / "config" / "config.yaml")
    assert {"model", "simulation", "campaign"} <= set(cfg)


def test_misspelt_top_level_section_is_named():
    cfg = load_yaml(REPO / "config" / "config.yaml")
    cfg["procesing"] = cfg.pop("processing")
    with pytest.raises(ValueError) as e:
        validate_config(cfg, source="my.yaml")
    msg = str(e.value)
    assert msg.startswith("my.yaml: unknown top-level section 'procesing' (did you mean 'processing'?)"), msg
    assert "config.schema.yaml" in msg


def test_section_schema_violation_names_the_key_path():
    cfg = load_yaml(REPO / "config" / "config.yaml")
    cfg["model"]["distortions"]["d19"]["extent_deg"] = 400.0
    with pytest.raises(
        ValueError,
        match=r"my.yaml: key 'model.distortions.d19.extent_deg': 400.0 is greater than "
        r"the maximum of 360 \[schema model.schema.yaml\]",
    ):
        validate_config(cfg, source="my.yaml")


def _strict_sections():
    cfg = load_yaml(REPO / "config" / "config.yaml")
    out = []
    for schema in sorted((REPO / "workflow" / "schemas").glob("*.schema.yaml")):
        section = schema.name.removesuffix(".schema.yaml")
        if section in cfg and load_yaml(schema).get("additionalProperties") is False:
            out.append(section)
    return out


@pytest.mark.parametrize("section", _strict_sections())
def test_every_section_schema_of_the_workflow_is_applied(section):
    """As the workflow's validate() calls: an unknown key in any section with a strict schema is refused."""
    cfg = load_yaml(REPO / "config" / "config.yaml")
    cfg[section]["no_such_key"] = 1
    with pytest.raises(
        ValueError, match=rf"key '{section}': unknown key 'no_such_key'.*\[schema {section}.schema.yaml\]"
    ):
        validate_config(cfg, source="my.yaml")


# ---------------------------------------------------------------------------- packaged resources
@pytest.mark.parametrize("folder,repo_folder", sorted(resources.MIRRORS.items()))
def test_package_folders_link_to_the_repository_folders(folder, repo_folder):
    """In a checkout the package's resource folders are the repository's (one copy of each file)."""
    packaged = REPO / "analysis" / "resources" / folder
    assert packaged.is_symlink(), f"{packaged} should be a symbolic link to {repo_folder}"
    assert packaged.resolve() == (REPO / repo_folder).resolve()


def test_every_schema_of_the_workflow_is_packaged():
    for schema in (REPO / "workflow" / "schemas").glob("*.schema.yaml"):
        section = schema.name.removesuffix(".schema.yaml")
        assert Path(str(resources.schema(section))).read_bytes() == schema.read_bytes()


def test_packaged_defaults_equal_the_repository_files():
    """The default compressor (Table 3.2) read from the package is the one the workflow reads by path."""
    from analysis.model import Compressor
    from analysis.rigdata.description import RigConfig

    assert Compressor.mit_three_stage() == Compressor.from_yaml(REPO / "config/compressors/mit_three_stage.yaml")
    assert RigConfig.mit_three_stage().data == RigConfig.from_yaml(REPO / "config/rigs/mit_three_stage.yaml").data


def test_a_users_compressor_path_wins(tmp_path):
    from analysis.model import Compressor

    text = (REPO / "config/compressors/mit_three_stage.yaml").read_text()
    assert "name:" in text
    mine = tmp_path / "mine.yaml"
    shutil.copy(REPO / "config/compressors/mit_three_stage.yaml", mine)
    data = load_yaml(mine)
    data["name"] = "my compressor"
    mine.write_text(yaml.safe_dump(data))
    assert Compressor.from_yaml(mine).name == "my compressor"
