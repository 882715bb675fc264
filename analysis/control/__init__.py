"""Active control (thesis Chapter 5): controllers as data, the model's closed loop, closed-loop stall points.

Typical use::

    from analysis.control import controllers_from_config, Layout, LoopSettings, LoopStructure
    from analysis.control import discrete_loop, closed_loop_stall_point
    ctrl = controllers_from_config(rig["control"])["DF"]
    structure = LoopStructure(layout, LoopSettings.from_rig(rig), n_perturbation=16)
    sp = closed_loop_stall_point(settings, compressor, distortion, structure, ctrl)

Usable without the workflow; imports :mod:`analysis.model` and :mod:`analysis.rigdata` only (never the
simulator, processing or sysid).
"""

from analysis.control.controllers import (
    Controller,
    Layout,
    controller_from_spec,
    controller_matrices,
    controllers_from_config,
    k_prime,
    layouts_from_config,
    real_gain,
    rotation_matrix,
)
from analysis.control.loop import (
    ClosedLoop,
    DiscreteController,
    LoopSettings,
    LoopStructure,
    discrete_loop,
    pade_loop,
    root_locus,
    rotate_plant,
)
from analysis.control.stall import ClosedLoopStall, closed_loop_stall_point

__all__ = [
    "Controller",
    "Layout",
    "controller_from_spec",
    "controller_matrices",
    "controllers_from_config",
    "k_prime",
    "layouts_from_config",
    "real_gain",
    "rotation_matrix",
    "ClosedLoop",
    "DiscreteController",
    "LoopSettings",
    "LoopStructure",
    "discrete_loop",
    "pade_loop",
    "root_locus",
    "rotate_plant",
    "ClosedLoopStall",
    "closed_loop_stall_point",
]
