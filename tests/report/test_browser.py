"""The report pages in a real browser (headless Debian Chromium): links, images, overflow, screenshots.

Built from the small fixture of ``pages.py`` (seconds, no workflow run). Skipped, with a message, when
``/usr/bin/chromium`` is absent (``.ci/run`` installs it). Screenshots go to ``$STALLSCOPE_SCREENSHOTS`` when set
(to look at them), else to the test's temporary folder.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pytest

import chromium
import pages

pytestmark = pytest.mark.skipif(
    not chromium.available(),
    reason=f"{chromium.CHROMIUM} not found: the browser test needs Debian's "
    "chromium (apt-get install -y chromium; .ci/run installs it)",
)

WIDTHS = (1280, 760)  # a desktop window and a narrow one


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    return pages.build_pages(tmp_path_factory.mktemp("report_pages"))


@pytest.fixture(scope="module")
def shots(tmp_path_factory):
    folder = os.environ.get("STALLSCOPE_SCREENSHOTS")
    return Path(folder) if folder else tmp_path_factory.mktemp("screenshots")


def _all_pages(site):
    return {"index": site.index, "recovery": site.recovery, **{f"run_{k}": v for k, v in site.run_reports.items()}}


@pytest.mark.parametrize("width", WIDTHS)
def test_links_images_and_overflow(site, width):
    """Every link resolves (files, and ids on this or the linked page), every image decodes, no text leaves the window."""
    for name, page in _all_pages(site).items():
        res = chromium.check_page(page, width=width)
        assert res["width"] == width, (name, res["width"])
        assert res["broken_links"] == [], (name, res["broken_links"])
        assert res["images"] and all(i["ok"] for i in res["images"]), (name, res["images"])
        assert res["overflow"] == [], (name, width, res["overflow"][:5])
        assert res["scrollWidth"] <= width, (name, width, res["scrollWidth"])


def test_index_shows_the_campaign(site):
    res = chromium.check_page(site.index)
    text = res["text"]
    # the embedded figures are the files' pixels (their size as written by the fixture)
    sizes = sorted((i["naturalWidth"], i["naturalHeight"]) for i in res["images"])
    assert sizes == sorted(pages.FIGURES.values())
    # status counts of the fixture's data-quality table: one run of each status
    assert "3 runs: 1 ok, 1 flagged, 1 UNUSABLE" in text
    # run list: every run of the sheet, a link to each report that exists, and the run without a report said so
    run_links = [h for h in res["links"] if re.fullmatch(r"runs/[^/]+/report\.html", h)]
    assert sorted(set(run_links)) == sorted(f"runs/{r}/report.html" for r in site.run_reports)
    assert all(f"run-{r}" in res["ids"] for r in site.sheet["run_id"])
    assert "s003 (no report)" in text
    # log warnings: the fixture log has 4 warning/error lines (one INFO line ignored), 3 types, in 1 of 2 logs
    assert "Warnings in the logs (4 lines in 1 of 2 logs)" in text
    assert "processing/batch_1.log" in " ".join(res["links"])
    # tables inline: the short table whole, the long one cut at 40 of its 60 rows with a link to the file
    assert "0.4702" in text and "First 40 of 60 rows" in text
    # provenance, chapters and products
    for needle in (
        "configuration hash",
        "git commit",
        "numpy",
        "Chapter 3: Compression system model",
        "Fig. 3.1",
        "Table 3.1",
        "not applicable to a simulated campaign",
    ):
        assert needle in text, needle


def test_run_report_shows_the_whole_record_and_readable_flags(site):
    res = chromium.check_page(site.run_reports["f002"])
    text = res["text"]
    duration = pages.RECORD_S  # the fixture's record length
    m = re.search(r"Whole record: ([0-9.]+) s \((\d+) samples at 500 Hz", text)
    assert m and float(m.group(1)) == pytest.approx(duration) and int(m.group(2)) == int(duration * 500), m
    assert "found dead" in text and "ADC rail" in text and "uses 15 of 16 wires" in text
    assert "np.int64" not in text and "conj u" not in text
    # metadata as key/value pairs, not one wide row
    assert "excitation_direction\ncounter" in text or "excitation_direction\tcounter" in text
    assert "../../index.html" in res["links"] and "../../index.html#run-f002" in res["links"]


def test_recovery_page_exact_zero_and_figures(site):
    res = chromium.check_page(site.recovery)
    text = res["all_text"]  # the table of every point is in a closed <details>
    assert len(res["images"]) >= 2  # King's law and truth-vs-estimate figures
    # the fixture has one truth exactly 0 and one 1e-17 (zero to rounding, 1e-16 of the largest entry 0.36)
    table = text.split("Every point")[1].split("Closed loop, one run")[0]
    assert table.count("0 (exact)") == 3  # the summary names the rule once, the two entries
    assert not re.search(r"[-−][1-9]\d{2}\.\d", table), "a dB value of an exact zero leaked"
    assert f"{20 * np.log10(abs(0.3 - 0.2j)):.1f}" in text  # the strong point in dB


def test_screenshots(site, shots):
    """Screenshots of the index (top, run list), a run report and the recovery page; none is blank."""
    from PIL import Image

    made = {
        "index_top": chromium.screenshot(site.index, shots / "index_top.png"),
        "index_runs": chromium.screenshot(site.index, shots / "index_runs.png", height=900, fragment="runs"),
        "run_report": chromium.screenshot(site.run_reports["f002"], shots / "run_report.png", height=2200),
        "recovery": chromium.screenshot(site.recovery, shots / "recovery.png", height=1800),
    }
    for name, png in made.items():
        img = np.asarray(Image.open(png).convert("L"), float)
        assert img.shape[1] == 1280, (name, img.shape)
        assert img.std() > 5 and (img < 128).mean() > 0.005, f"{name}: screenshot looks blank"
