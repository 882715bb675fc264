"""``stallscope control``: with zero gain the closed-loop stall point is the open-loop one that ``stallscope model``
finds by its own search (two independent paths), and DF control moves it to lower flow (thesis Table 5.2)."""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
STALLSCOPE = Path(sys.executable).with_name("stallscope")


def _json(*args):
    r = subprocess.run([str(STALLSCOPE), *args, "--json"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout)


def test_zero_gain_closed_loop_is_the_open_loop_and_df_extends_the_range():
    open_loop = _json("model", "stall-point", "--distortion", "1.9")
    zero = _json("control", "stall-point", "--controller", "DF", "--gain", "0", "--distortion", "1.9")
    df = _json("control", "stall-point", "--controller", "DF", "--distortion", "1.9")
    phi_open = open_loop["stall_flow_coefficient"]
    assert abs(zero["stall_flow_coefficient"] - phi_open) < 2e-4, (zero, open_loop)
    assert df["stall_flow_coefficient"] < phi_open - 0.005
