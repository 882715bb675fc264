"""The simulator's YAML writers emit with libyaml where that is the same text (slice S5 of issue 11): the text
equals PyYAML's pure-Python ``yaml.safe_dump`` of the same data (the plain reference), for manifest- and
truth-summary-like documents of printable-ASCII strings (libyaml's path) and of strings with escapes (PyYAML's)."""

from __future__ import annotations

import string

import numpy as np
import pytest
import yaml

from analysis.rigdata.formats import _plain, _printable_ascii, _yaml_text, write_manifest

#: Words of the documents: YAML's indicators and look-alikes of other types (quoted by the emitter), printable ASCII.
ASCII_WORDS = ["forced", "d19", "p7.0", "co", "x: y", "- dash", "#hash", "yes", "null", "1e5", "", " pad ", "q'uote"]
ASCII_WORDS += ['d"q', "back\\slash", "{brace}", "[b]", "key: ", " lead", "trail ", ".inf", "NaN", "2026-01-01", "On"]
ASCII_WORDS += list(string.punctuation)
#: Words that need escapes (double-quoted scalars): non-ASCII, tabs, newlines, control characters.
ESCAPED_WORDS = ["φ", "ω_r", "a\tb", "a\nb", "\x07bell"]


def _document(rng, words) -> dict:
    """A manifest-like nested document: the scalar kinds, strings that need quoting, long lists and strings."""
    run = {
        "run_id": "_".join(rng.choice(words[:4], 3)),
        "duration_s": float(rng.uniform(1, 100)),
        "excitation_frequency": float(rng.choice([np.nan, rng.uniform(0, 2)])),
        "count": int(rng.integers(-(10**6), 10**6)),
        "flag": bool(rng.integers(2)),
        "note": " ".join(rng.choice(words, int(rng.integers(1, 60)))),
    }
    return {
        "format": "stallscope-run-manifest",
        "run": run,
        "files": [{"file": f"f{i}.h5", str(rng.choice(words)): str(rng.choice(words))} for i in range(4)],
        "labels": [" ".join(rng.choice(words, int(rng.integers(1, 30)))) for _ in range(3)],
        "vector": rng.normal(size=int(rng.integers(0, 40))) * 10.0 ** rng.integers(-12, 12),
        "matrix": rng.normal(size=(3, 4)),
        "nested": {"empty": {}, "none": None, "ints": list(range(int(rng.integers(0, 30)))), "tiny": 1e-300},
        "inf": float("inf"),
        "text": "line one\nline two: with colon",
    }


@pytest.mark.parametrize("escapes", [False, True])
@pytest.mark.parametrize("flow_style", [None, False])
def test_yaml_text_is_pure_python_safe_dump(flow_style, escapes):
    rng = np.random.default_rng(5)
    words = ASCII_WORDS + (ESCAPED_WORDS if escapes else [])
    options = {} if flow_style is False else {"default_flow_style": None}
    for _ in range(120):
        data = _plain(_document(rng, words))
        reference = yaml.safe_dump(data, sort_keys=False, width=120, **options)
        assert _yaml_text(data, **options) == reference


def test_printable_ascii_finds_every_string():
    assert _printable_ascii({"a": [1, 2.5, None, {"b": ("c", "d e")}]})
    for bad in ("φ", "a\tb", "a\nb", "\x07"):
        assert not _printable_ascii({"a": [1, {"b": ["c", bad]}]})
        assert not _printable_ascii({bad: 1})


def test_manifest_file_is_pure_python_safe_dump(tmp_path):
    rng = np.random.default_rng(6)
    manifest = _document(rng, ASCII_WORDS)
    path = write_manifest(tmp_path / "run", manifest)
    assert path.read_text() == yaml.safe_dump(_plain(manifest), sort_keys=False, default_flow_style=None, width=120)
