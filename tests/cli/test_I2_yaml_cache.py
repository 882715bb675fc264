"""load_yaml parses a file's text once per process: each caller gets its own copy, and an edited file is re-read."""

from __future__ import annotations

import pytest
import yaml

from analysis import config


def test_each_load_is_a_fresh_equal_copy(tmp_path):
    path = tmp_path / "rig.yaml"
    path.write_text("hotwires:\n  angles_deg: [0.0, 22.5]\n  wire_temperature_K: 500\nname: mit\n")
    first = config.load_yaml(path)
    first["hotwires"]["angles_deg"].append(45.0)  # the caller's copy only
    first["extra"] = 1
    second = config.load_yaml(path)
    assert second == yaml.safe_load(path.read_text())  # the reference parser
    assert second["hotwires"] is not first["hotwires"]


def test_an_edited_file_is_parsed_again(tmp_path):
    path = tmp_path / "compressor.yaml"
    path.write_text("mean_radius_m: 0.286\n")
    assert config.load_yaml(path) == {"mean_radius_m": 0.286}
    path.write_text("mean_radius_m: 0.3\n")  # same size and, on a coarse clock, the same mtime: the text decides
    assert config.load_yaml(path) == {"mean_radius_m": 0.3}


def test_errors_are_not_cached_and_name_the_file(tmp_path):
    bad, good = tmp_path / "bad.yaml", tmp_path / "good.yaml"
    bad.write_text("a: 1\na: 2\n")
    for _ in range(2):
        with pytest.raises(ValueError, match=r"bad\.yaml: line 2: duplicate key 'a'"):
            config.load_yaml(bad)
    good.write_text("a: 1\n")
    other = tmp_path / "other.yaml"
    other.write_text("a: 1\n")  # the same text in another file: its own name in messages, the same data
    assert config.load_yaml(good) == config.load_yaml(other) == {"a": 1}
    listed = tmp_path / "list.yaml"
    listed.write_text("- 1\n")
    assert config.load_yaml(listed, mapping=False) == [1]
    with pytest.raises(ValueError, match=r"list\.yaml: expected a rig description .*found a list"):
        config.load_yaml(listed, what="rig description")  # parsed before, still checked as a mapping


def test_the_cache_is_bounded(tmp_path):
    for k in range(config._PARSED_MAX + 5):
        p = tmp_path / f"m{k}.yaml"
        p.write_text(f"run_id: run_{k}\n")
        assert config.load_yaml(p) == {"run_id": f"run_{k}"}
    assert len(config._PARSED) <= config._PARSED_MAX
