"""`stallscope model` end to end through the installed console entry (subprocess), JSON checked."""

import json
import subprocess
import sys

import pytest


def run(*args):
    return subprocess.run([sys.executable, "-m", "analysis.cli", *args], capture_output=True, text=True, timeout=120)


def test_stall_point_json_uniform_matches_closed_form_neighbourhood():
    r = run("model", "stall-point", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["distortion"]["uniform"] is True
    # uniform flow with loss lags stalls a little left of the peak of psi (phi = 0.4682)
    assert 0.455 < out["stall_flow_coefficient"] < 0.4682
    assert abs(out["neutral_eigenvalue"][0]) < 1e-5


def test_tf_json_layout_and_negative_frequencies():
    r = run("model", "tf", "--phi", "0.5", "--freq", "0.2,0.4", "--negative", "--harmonics", "1,2", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["frequency"] == [-0.4, -0.2, 0.2, 0.4]
    resp = out["response"]
    assert len(resp) == 2 and len(resp[0]) == 2 and len(resp[0][0]) == 4
    # uniform flow: off-diagonal harmonics do not couple
    assert max(abs(v) for z in resp[0][1] for v in z) < 1e-12


@pytest.mark.parametrize(
    "args,msg",
    [
        (("model", "modes", "--phi", "-0.2"), "mean_flow must be a positive"),
        (("model", "stall-point", "--distortion", "1.9", "--extent", "400"), "extent_deg must lie in (0, 360]"),
        (("model", "tf", "--phi", "0.5", "--freq", "a:b"), "--freq must be"),
    ],
)
def test_bad_input_gives_one_line_error(args, msg):
    r = run(*args)
    assert r.returncode == 1  # a user error (2 = argparse usage errors)
    assert msg in r.stderr
