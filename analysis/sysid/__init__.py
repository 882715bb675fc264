"""System identification (thesis Appendices D and E).

* :func:`fit_frd` - common-denominator rational fit (Levy start, SK iteration with weight-orthonormalised
  polynomial bases, NLS refinement, known dynamics, weighting, log criterion, stability enforcement); its options
  are one :class:`FitSettings`, its steps the modules ``problem``, ``bases``, ``sk``, ``residues``, ``refine``.
* :func:`select_order` - order selection against the data's STD.
* :func:`realize` - balanced (Hankel-SVD) or modal state-space realization, also for unstable models.
* :mod:`analysis.sysid.paramid` - parameter identification of the extended Hynes-Greitzer model (App. E).
* :mod:`analysis.rigdata.frd` - the FRD data format (NPZ/CSV) shared with measurement processing.
"""

from analysis.sysid.fit import FitResult, FitSettings, FitWarning, fit_frd
from analysis.sysid.model import RationalModel
from analysis.sysid.realization import StateSpaceModel, realize
from analysis.sysid.select import OrderSelection, select_order

__all__ = [
    "FitResult",
    "FitSettings",
    "FitWarning",
    "fit_frd",
    "RationalModel",
    "StateSpaceModel",
    "realize",
    "OrderSelection",
    "select_order",
]
