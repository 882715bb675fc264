"""CPU of the control stage's science, warm (imports and the setup paid once), piece by piece (issue 11):

* Fig. 5.2: the offset sweep of one controller (HFC, 19 offsets, warm-started searches);
* the LQG design of one distortion (d08: slope tuning, Kalman-bandwidth bisection, reductions);
* the vane-limit study: one saturated stall point (DF, 6 deg, 0.1 start: a bisection of saturated simulations);
* §5.4.1 (a): one critical amplitude (psi curvature, LSODA bisection).

Plain script (one core)::

    .venv/bin/python benchmarks/bench_C_control_stage.py
"""

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from analysis.config import load_config  # noqa: E402
from analysis.control.nonlinear import critical_amplitude  # noqa: E402
from analysis.control.products import ControlSetup, lqg_controllers, offset_sweep  # noqa: E402
from analysis.control.saturation import saturated_stall_point  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
_CFG = load_config(REPO / "config/config.yaml")  # validated: the schemas' defaults filled in
SETUP = ControlSetup.from_config(_CFG["control"], _CFG["model"], root=REPO)
OPEN_D08 = SETUP.stall("d08", None).mean_flow


def sweep():
    return offset_sweep(SETUP, "d08", {"HFC": SETUP.controllers["HFC"]}, np.linspace(-90, 90, 19))


def lqg():
    return lqg_controllers(SETUP, distortions=["d08"])


def vane_limit():
    ctrl = SETUP.controllers["DF"]
    linear = SETUP.stall("d08", ctrl).mean_flow
    solver = SETUP.settings.solver(SETUP.compressor, SETUP.distortion("d08"))
    return saturated_stall_point(solver, SETUP.structure("upstream_16"), ctrl, np.deg2rad(6.0), 0.1, linear, OPEN_D08)


def amplitude():
    lin = SETUP.settings.linear(SETUP.compressor, SETUP.distortion("d08"), OPEN_D08 * 1.01)
    return critical_amplitude(lin, characteristic="psi").amplitude


def main():
    print(f"{'piece':<28s} {'CPU s':>8s}")
    for name, fn in (("offset sweep, HFC x 19", sweep), ("LQG design d08", lqg), ("vane limit, 1 point", vane_limit)):
        c0 = time.process_time()
        fn()
        print(f"{name:<28s} {time.process_time() - c0:8.2f}")
    c0 = time.process_time()
    amplitude()
    print(f"{'critical amplitude (psi)':<28s} {time.process_time() - c0:8.2f}")


if __name__ == "__main__":
    main()
