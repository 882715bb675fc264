"""Importing the processing steps does not import scipy.ndimage (stall.prestall_analysis imports it when it runs).

Every processing job imports ``analysis.processing.steps`` (and with it ``processing.stall``); scipy.ndimage costs
about 0.4-0.7 s of CPU to import, and only the stall figures and the recovery report use it.
"""

import subprocess
import sys


def test_steps_import_leaves_scipy_ndimage_out():
    code = "import sys, analysis.processing.steps; print('scipy.ndimage' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "False"
