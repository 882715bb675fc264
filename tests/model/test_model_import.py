"""Importing the model does not import scipy.optimize (``stall.stall_point`` imports ``brentq`` when it refines).

Most jobs import :mod:`analysis.model` for the linear model only (the simulator, the sysid fits, the processing
figures' model overlays); scipy.optimize costs ~0.5 s of CPU to import. The stall search itself is checked
against the thesis numbers in ``tests/model``.
"""

import subprocess
import sys


def test_model_import_leaves_scipy_optimize_out():
    code = "import sys, analysis.model, analysis.model.settings; print('scipy.optimize' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "False"
