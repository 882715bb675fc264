"""The report's parts without a browser: catalog and Snakemake marks, tables, dB of exact zeros, envelopes, logs."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from analysis.report import catalog as cat
from analysis.report.render import fmt_db, read_table

REPO = Path(__file__).resolve().parents[2]
CATALOG, CHAPTERS = REPO / "workflow" / "report" / "catalog", REPO / "workflow" / "report" / "chapters.yaml"


def test_every_catalog_entry_has_a_chapter_of_chapters_yaml():
    keys = {c["key"] for c in cat.load_chapters(CHAPTERS)}
    entries = cat.load_catalog(CATALOG)
    assert entries and all(e["chapter"] in keys for e in entries), [
        e["id"] for e in entries if e["chapter"] not in keys
    ]


@pytest.mark.parametrize(
    "ident, label, chapter",
    [
        ("fig_3_2", "Fig. 3.2", "3"),
        ("table_E_1_model", "Table E.1 (model)", "E"),
        ("fig_C_4", "Fig. C.4", "C"),
        ("fig_4_10_experiment", "Fig. 4.10 (experiment)", "4"),
    ],
)
def test_labels_and_chapters_from_thesis_numbers(ident, label, chapter):
    assert cat.label_of(ident) == label
    assert cat.chapter_of({"id": ident}) == chapter


def test_unnumbered_entry_without_chapter_is_an_error(tmp_path):
    (tmp_path / "x.yaml").write_text("- {id: thing, title: T, files: [a.csv]}\n")
    with pytest.raises(ValueError, match=r"x.yaml: entry thing has no thesis number .* no 'chapter' field"):
        cat.load_catalog(tmp_path)


def test_snakemake_marks_every_catalog_file_with_its_caption(tmp_path):
    """Each catalogued file → its chapter's title, and a caption file that docutils renders to the catalog text."""
    import jinja2
    from docutils.core import publish_parts

    sm = cat.SnakemakeCatalog(CATALOG, CHAPTERS, tmp_path / "captions")
    titles = {c["key"]: c["title"] for c in cat.load_chapters(CHAPTERS)}
    for e in sm.entries:
        for f in e["files"]:
            mark = sm.mark(f)
            owner = sm.by_file[f]
            assert mark.category == titles[owner["chapter"]] and mark.subcategory.startswith(owner["label"])
            html = publish_parts(jinja2.Template(Path(mark.caption).read_text()).render(), writer="html")["body"]
            words = " ".join(owner["caption"].split()).split(" ")[:6]
            assert " ".join(words).replace("<", "&lt;") in " ".join(html.split()), (f, html[:300])
    assert sm.mark("runs/x/report.html") is None


def test_snakemake_mark_of_a_wildcard_output_picks_the_entry_by_value(tmp_path):
    import jinja2

    sm = cat.SnakemakeCatalog(CATALOG, CHAPTERS, tmp_path / "captions")
    mark = sm.mark("figures/{fig}.png")
    wc = {"fig": "fig_3_5"}
    assert mark.category(wc) == "Chapter 3: Compression system model"
    assert mark.subcategory(wc).startswith("Fig. 3.5")
    text = jinja2.Template(Path(mark.caption).read_text()).render(
        snakemake=SimpleNamespace(wildcards=SimpleNamespace(**wc))
    )
    assert "0.8 dynamic head stall point" in text and "1.9 dynamic heads" not in text  # Fig. 3.5's caption, not 3.4's
    assert mark.labels(wc) == {"product": "fig_3_5", "file": "figure (PNG)"}


def test_tables_from_csv_and_markdown_agree(tmp_path):
    import pandas as pd

    from analysis.report.io import write_table

    df = pd.DataFrame(
        {"quantity": ["phi_stall", "lambda"], "thesis": [0.469, -0.31], "stallscope": [0.470216, -0.321567]}
    )
    write_table(df, tmp_path / "t.csv")
    a, b = read_table(tmp_path / "t.csv"), read_table(tmp_path / "t.md")
    assert a["columns"] == b["columns"] == ["quantity", "thesis", "stallscope"]
    assert a["rows"] == b["rows"] == [["phi_stall", "0.469", "0.4702"], ["lambda", "-0.31", "-0.3216"]]
    assert read_table(tmp_path / "t.csv", max_rows=1)["truncated"]
    (tmp_path / "empty.md").write_text("no table\n")
    with pytest.raises(ValueError, match="empty.md: no Markdown table"):
        read_table(tmp_path / "empty.md")


def test_db_of_exact_zeros():
    assert fmt_db(0.0) == "0 (exact)"
    assert fmt_db(1e-17, reference=0.36) == "0 (exact)"  # zero to rounding: 20 log10 would say -340 dB
    assert fmt_db(0.1) == "-20.0" and fmt_db(1e-6, reference=0.36) == "-120.0"


def test_envelope_keeps_every_excursion_of_a_long_record():
    from analysis.processing.run_report import envelope

    fs, T = 500.0, 60.0
    t = np.arange(int(fs * T)) / fs
    y = np.sin(2 * np.pi * 0.7 * t)
    y[12345] = 5.0  # one spike
    y[20000:20100] = np.nan
    te, ye, k = envelope(t, y, max_points=3000)
    assert te.size <= 3000 and k == int(np.ceil(t.size / 1500))
    assert te[0] == 0.0 and te[-1] > T - k / fs  # the whole record
    assert np.nanmax(ye) == 5.0 and np.nanmin(ye) == pytest.approx(np.nanmin(y))
    short_t, short_y, k1 = envelope(t[:100], y[:100])
    assert k1 == 1 and np.array_equal(short_y, y[:100])


def test_augmented_channel_names_follow_the_layout_of_augmented_inputs():
    """Eq. 3.75: a positive frequency is a co-rotating wave; the conjugate channel is the opposite wave."""
    from analysis.processing.transfer import augmented_channel_name, augmented_inputs

    u_at, u_opp = np.zeros(4, complex), np.zeros(4, complex)
    u_at[2] = 1.0  # harmonic 2 at the (positive) frequency itself: the co-rotating wave
    u_opp[1] = 1.0  # harmonic 1 at the opposite frequency: the counter-rotating wave, in channel conj u1
    z = augmented_inputs(u_at, u_opp)
    j2, j1 = [int(j) for j in np.flatnonzero(z)]
    assert augmented_channel_name(j2, +1) == "AGV harmonic 2 co-rotating"
    assert augmented_channel_name(j1, +1) == "AGV harmonic 1 counter-rotating"
    assert augmented_channel_name(j2, -1) == "AGV harmonic 2 counter-rotating"
    assert augmented_channel_name(0, -1) == "AGV harmonic 0"


def test_log_warnings_grouped_by_type(tmp_path):
    from analysis.report.quality import message_type, scan_logs

    (tmp_path / "logs" / "a").mkdir(parents=True)
    (tmp_path / "logs" / "a" / "x.log").write_text(
        "WARNING m: r1: hot-wire 3: 1.5 % out\nINFO m: fine\nWARNING m: r2: hot-wire 9: 0.25 % out\n"
    )
    (tmp_path / "logs" / "y.log").write_text("/p/f.py:3: RuntimeWarning: divide by zero\nERROR m: broken\n")
    res = scan_logs(tmp_path / "logs", tmp_path / "reports" / "index.html", run_ids={"r1", "r2"})
    assert (res["n"], res["n_logs"], res["n_scanned"]) == (4, 2, 2)
    # errors first, then by count: the two hot-wire lines of runs r1 and r2 are one type
    assert [(g["level"], g["n"]) for g in res["groups"]] == [("ERROR", 1), ("WARNING", 2), ("RuntimeWarning", 1)]
    assert res["groups"][1]["text"] == "hot-wire #: # % out"
    assert (
        message_type("r1: hot-wire 3: 1.5 % out", "r1")
        == message_type("r1: hot-wire 9: 0.25 % out", "r1")
        == "hot-wire #: # % out"
    )
    assert res["groups"][-1]["logs"][0]["href"].startswith("../logs/")


def test_provenance_hash_and_git(tmp_path):
    from analysis.report.provenance import config_hash, git_commit

    cfg = {"b": [1, 2], "a": {"x": 0.5}}
    expected = hashlib.sha256(b'{"a":{"x":0.5},"b":[1,2]}').hexdigest()[:16]
    assert config_hash(cfg) == expected == config_hash(json.loads(json.dumps(cfg)))
    assert git_commit(tmp_path) == "unknown (not a git checkout)"


def test_operating_point_line():
    from analysis.report.index import operating_point

    row = {
        "distortion_magnitude": 1.9,
        "distortion_extent_deg": 120,
        "screen_angle_deg": 0,
        "mean_flow": 0.4683,
        "end_flow": float("nan"),
        "controller": "DF",
        "excitation_harmonic": 1,
        "excitation_frequency": 0.4,
        "excitation_amplitude_deg": 2,
        "excitation_direction": "counter",
    }
    assert operating_point(row) == (
        "1.9 dyn. heads over 120°; φ = 0.468; controller DF; excitation: harmonic 1 at 0.4 ω_r counter-rotating, 2°"
    )
    assert (
        operating_point({"distortion_magnitude": 0, "mean_flow": 0.48, "end_flow": 0.463, "excitation_harmonic": -1})
        == "uniform flow; φ 0.480 → 0.463"
    )


def test_fmt_shows_numpy_scalars_inside_lists_plainly():
    """str() of a list of numpy scalars reads [np.int64(4), np.float64(0.5)] (numpy >= 2); a table cell must not."""
    from analysis.report.render import fmt

    assert fmt([np.int64(4), np.float64(0.5), np.float64("nan")]) == "[4, 0.5, —]"
    assert fmt(np.array([1, 16])) == "[1, 16]"
    assert fmt((np.bool_(True),)) == "[yes]"
