"""The extended Hynes–Greitzer compressor model (thesis Chapter 3).

Typical use::

    from analysis.model import Compressor, Distortion, solve_steady_state, linearize, stall_point
    comp = Compressor.from_yaml("config/compressors/mit_three_stage.yaml")
    dist = Distortion.square(magnitude=1.9, extent_deg=120, center_deg=180)
    op = solve_steady_state(comp, dist, mean_flow=0.5, model="xhg", n_steady=32)
    lin = linearize(op, n_perturbation=16)
    g = lin.transfer_function([0.4, -0.4])        # (4, 4, 2) complex, [output, input, freq]
    sp = stall_point(comp, dist)                   # sp.mean_flow, sp.eigenvalue

The model at a point with the numerics of the ``model:`` config section (the one builder)::

    settings = ModelSettings.from_config(config["model"])
    steady, lin = operating_point(comp, Distortion.from_run_row(row), row["mean_flow"], settings)
"""

from analysis.model.compressor import Compressor
from analysis.model.distortion import Distortion, dc60
from analysis.model.linear import LinearModel, Mode, linearize
from analysis.model.settings import ModelSettings, OperatingPoint, operating_point
from analysis.model.stall import OperatingPointSolver, StallPoint, growth_rate, stall_point
from analysis.model.steady import MODELS, SteadyState, SteadyStateError, solve_steady_state

__all__ = [
    "Compressor",
    "Distortion",
    "dc60",
    "LinearModel",
    "Mode",
    "linearize",
    "OperatingPointSolver",
    "StallPoint",
    "growth_rate",
    "stall_point",
    "MODELS",
    "SteadyState",
    "SteadyStateError",
    "solve_steady_state",
    "ModelSettings",
    "OperatingPoint",
    "operating_point",
]
