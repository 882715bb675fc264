"""The uniform-flow parameters of thesis Eq. E.1 of a compressor (identified in App. E).

``xi = [mu_r, mu_s, mu_a, x_m, r, tau_f, dpsi/dphi, dpsi/dgamma, k_t]`` at a mean flow, and the quantities that
stay fixed in the identification (:class:`UniformFlowPoint`). A model fact: the simulator records them as the
truth of uniform-flow runs, the identification (:mod:`analysis.sysid.paramid`) starts from them.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["UniformFlowPoint", "nominal_parameters"]


@dataclass(frozen=True)
class UniformFlowPoint:
    """Fixed (not identified) quantities of a uniform-flow operating point.

    Attributes
    ----------
    phi : float
        Mean flow coefficient.
    dpsi_i_dphi : float
        Slope of the isentropic characteristic at ``phi``.
    mu_i, b_r, b_s, l1, l4, b_G : float
        Geometry (thesis Table 3.2).
    """

    phi: float
    dpsi_i_dphi: float
    mu_i: float
    b_r: float
    b_s: float
    l1: float
    l4: float
    b_G: float


def nominal_parameters(compressor, phi: float) -> tuple[dict, UniformFlowPoint]:
    """Nominal ``xi_0`` (geometric and characteristic values) and the fixed point from a ``Compressor``.

    ``k_t`` follows from the steady uniform-flow throttle balance ``psi(phi) = k_t phi^2 / 2``
    (Eqs. 3.34, 3.65 with ``p_t1 = p_s6 = 0``).

    Parameters
    ----------
    compressor : Compressor
        Geometry, losses and characteristics (Table 3.2).
    phi : float
        Mean flow coefficient of the uniform-flow point.

    Returns
    -------
    xi0 : dict
        ``{name: value}`` for ``mu_r, mu_s, mu_a, x_m, r, tau_f, dpsi_dphi, dpsi_dgamma, k_t`` (Eq. E.1;
        nondimensional, ``dpsi_dgamma`` per rad of AGV deflection).
    fixed : UniformFlowPoint
        The quantities held fixed in the identification.
    """
    xi0 = {
        "mu_r": compressor.mu_r,
        "mu_s": compressor.mu_s,
        "mu_a": compressor.mu_a,
        "x_m": compressor.x_m,
        "r": compressor.reaction,
        "tau_f": compressor.tau_f,
        "dpsi_dphi": float(compressor.dpsi_dphi(phi)),
        "dpsi_dgamma": float(compressor.dpsi_dgamma(phi)),
        "k_t": float(2 * compressor.psi(phi) / phi**2),
    }
    fixed = UniformFlowPoint(
        phi=float(phi),
        dpsi_i_dphi=float(compressor.dpsi_i_dphi(phi)),
        mu_i=compressor.mu_i,
        b_r=compressor.b_r,
        b_s=compressor.b_s,
        l1=compressor.l1,
        l4=compressor.l4,
        b_G=compressor.b_G,
    )
    return xi0, fixed
