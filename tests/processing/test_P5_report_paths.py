"""The cheaper paths of a batch job's run reports (slice P5 of issue 11) give what the plain ones gave, bit for bit:
the quick-look raster, the calibration JSON read three times a run and the page template compiled at import."""

import json

import numpy as np
import pytest

from analysis.processing import pipeline
from analysis.report import quicklook as q
from analysis.report.render import environment


def _plain_raster(top, bottom, colours, height):
    """The raster the plain way: each trace's span painted column by column, later traces over earlier ones."""
    width = top.shape[0]
    image = np.zeros((height, width), np.uint8)
    for j, colour in enumerate(colours):
        for c in range(width):
            if bottom[c, j] >= top[c, j]:
                image[top[c, j] : bottom[c, j] + 1, c] = colour
    return image


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_raster_paints_the_spans_as_the_plain_loop(seed):
    rng = np.random.default_rng(seed)
    width, height, m = 97, 41, 13
    lo = rng.normal(size=(width, m)).cumsum(axis=0) * 0.1
    hi = lo + np.abs(rng.normal(size=(width, m)))
    lo[rng.random((width, m)) < 0.1] = np.nan  # empty columns
    hi[:3] += 50.0  # spans clipped at the top
    top, bottom = q.span_rows(lo, hi, (-2.0, 2.0), height)
    colours = np.arange(m) % 10 + 1
    got = q.raster(top, bottom, colours, height)
    assert got.dtype == np.uint8 and got.shape == (height, width)
    np.testing.assert_array_equal(got, _plain_raster(top, bottom, colours, height))


def test_raster_of_nothing_is_blank():
    top = np.full((5, 2), 7)
    bottom = np.full((5, 2), -1)
    np.testing.assert_array_equal(q.raster(top, bottom, np.array([1, 2]), 7), np.zeros((7, 5), np.uint8))


def test_calibration_json_is_the_file_parsed_and_each_read_a_copy(tmp_path):
    path = tmp_path / "calibration.json"
    doc = {"fits": [{"wire": 0, "A": 1.5, "B": 0.25, "max_error": None, "pts": [[1.0, 2.0]]}], "runs": ["cal_1"]}
    path.write_text(json.dumps(doc))
    first = pipeline.read_calibration_json(path)
    assert first == json.loads(path.read_text()) and type(first) is dict
    first["fits"][0]["pts"].append("changed")
    first["runs"].clear()
    again = pipeline.read_calibration_json(path)
    assert again == doc
    assert again is not first and again["fits"] is not first["fits"]


@pytest.mark.parametrize("module, template", [("run_report", "run_report.html"), ("recovery", "recovery.html")])
def test_the_page_templates_are_compiled_at_import(module, template):
    import importlib

    importlib.import_module(f"analysis.processing.{module}")
    env = environment()
    assert any(key[1] == template for key in env.cache.keys())  # importing the page's module compiled it
    assert env.get_template(template) is env.get_template(template)
