"""Figures of the system-identification stage: D.1, D.2 (bases), 4.22 (pole-zero maps), E.1 (parameter ID).

Functions return a :class:`matplotlib.figure.Figure` (:mod:`analysis.report.plots`, no pyplot); the workflow steps
save them with :func:`analysis.report.plots.save_figure`.
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import chebyshev as npcheb

from analysis.report.plots import finished, memoise_passes, new_figure, phase_axis, tight_layout


def basis_similarity(kind: str, degrees, n_grid: int = 400) -> np.ndarray:
    """Cosine of the angle between consecutive basis functions of degree j and j+1 on [0, 1] (uniform grid).

    Near 1 means the two functions are nearly parallel - the self-similarity of App. D.2.

    Parameters
    ----------
    kind : {"monomial", "chebyshev"}
        Standard powers ``x^j`` (Fig. D.1) or Chebyshev polynomials ``T_j(2x - 1)`` (Fig. D.2).
    degrees : iterable of int
        Degrees ``j`` of the first function of each pair.
    n_grid : int
        Number of grid points on [0, 1] (scaled frequency ``omega / omega_max``).

    Returns
    -------
    ndarray, shape (len(degrees),)
        The cosines, in [0, 1].
    """
    x = np.linspace(0, 1, n_grid)
    out = []
    for j in degrees:
        if kind == "monomial":
            a, b = x**j, x ** (j + 1)
        else:
            a, b = npcheb.chebval(2 * x - 1, np.eye(j + 2)[j]), npcheb.chebval(2 * x - 1, np.eye(j + 2)[j + 1])
        out.append(abs(a @ b) / (np.linalg.norm(a) * np.linalg.norm(b)))
    return np.array(out)


def basis_condition(kind: str, degrees, n_grid: int = 400) -> np.ndarray:
    """2-norm condition number of the basis matrix ``[p_0(x_k) .. p_n(x_k)]`` on a uniform grid of [0, 1].

    Parameters
    ----------
    kind : {"monomial", "chebyshev"}
        Standard powers ``x^j`` or Chebyshev polynomials ``T_j(2x - 1)``.
    degrees : iterable of int
        Highest degrees ``n`` of the matrices.
    n_grid : int
        Number of grid points on [0, 1].

    Returns
    -------
    ndarray, shape (len(degrees),)
        Ratio of the largest to the smallest singular value of each matrix.
    """
    x = np.linspace(0, 1, n_grid)
    out = []
    for n in degrees:
        M = np.vander(x, n + 1, increasing=True) if kind == "monomial" else npcheb.chebvander(2 * x - 1, n)
        s = np.linalg.svd(M, compute_uv=False)
        out.append(s[0] / s[-1])
    return np.array(out)


def _plot_basis(ax, kind: str, max_degree: int) -> None:
    """Basis functions of degree 1..max_degree on the scaled frequency range [0, 1]."""
    x = np.linspace(0, 1, 400)
    for j in range(1, max_degree + 1):
        if kind == "monomial":
            ax.plot(x, x**j, label=f"$x^{{{j}}}$")
        else:
            ax.plot(x, npcheb.chebval(2 * x - 1, np.eye(j + 1)[j]), label=f"$T_{{{j}}}$")
    ax.set_xlabel("scaled frequency x = ω/ω_max")
    ax.set_ylabel("$x^j$" if kind == "monomial" else "$T_j(2x-1)$")
    name = "standard polynomials $x^j$" if kind == "monomial" else "Chebyshev polynomials $T_j(2x-1)$"
    ax.set_title(f"{name}, j = 1..{max_degree}")
    ax.legend(ncol=2, fontsize=8)


def _basis_figure(kind: str, max_degree: int):
    """Two-panel figure with the basis functions on the left; returns the figure and the right axes."""
    fig, (ax, ax2) = new_figure(1, 2, figsize=(10, 4))
    _plot_basis(ax, kind, max_degree)
    return fig, ax2


def fig_D_1(max_degree: int = 8):
    """Self-similarity of the standard polynomials x^j on the scaled frequency range [0, 1] (Fig. D.1).

    Parameters
    ----------
    max_degree : int
        Highest degree plotted in the left panel (``sysid.bases.max_degree``).

    Returns
    -------
    matplotlib.figure.Figure
        Left: ``x^j``, j = 1..max_degree; right: the cosine between consecutive monomials and Chebyshev
        polynomials (:func:`basis_similarity`).
    """
    fig, ax2 = _basis_figure("monomial", max_degree)
    deg = np.arange(1, 20)
    ax2.plot(deg, basis_similarity("monomial", deg), "o-", label="$x^j$ vs $x^{j+1}$")
    ax2.plot(deg, basis_similarity("chebyshev", deg), "s-", label="$T_j$ vs $T_{j+1}$ (Fig. D.2)")
    ax2.set_xlabel("degree j")
    ax2.set_ylabel("cosine of the angle on [0, 1]")
    ax2.set_ylim(-0.05, 1.05)
    ax2.set_title("self-similarity of consecutive basis functions")
    ax2.legend(fontsize=8)
    tight_layout(fig, memoise=True)
    return memoise_passes(finished(fig))


def fig_D_2(max_degree: int = 8, conditioning: dict | None = None):
    """Chebyshev polynomials on [0, 1] (Fig. D.2) and measured condition numbers of the SK problem.

    Parameters
    ----------
    max_degree : int
        Highest degree plotted in the left panel (``sysid.bases.max_degree``).
    conditioning : dict, optional
        ``{basis: (orders, levy_condition, max_sk_condition)}`` measured by the workflow on a test system;
        plotted in a second panel beside the condition of the plain basis matrices on [0, 1].

    Returns
    -------
    matplotlib.figure.Figure
        Left: ``T_j(2x - 1)``, j = 1..max_degree; right: condition numbers against the degree.
    """
    fig, ax2 = _basis_figure("chebyshev", max_degree)
    deg = np.arange(1, 21)
    ax2.semilogy(deg, basis_condition("monomial", deg), "k--", label="basis matrix on [0,1]: $x^j$")
    ax2.semilogy(deg, basis_condition("chebyshev", deg), "k:", label="basis matrix on [0,1]: $T_j$")
    if conditioning:
        styles = {"monomial": ("C0", "o"), "chebyshev": ("C1", "s"), "orthonormal": ("C2", "^")}
        for b, (orders, levy, sk) in conditioning.items():
            c, mk = styles.get(b, ("C3", "x"))
            ax2.semilogy(orders, levy, color=c, marker=mk, ls="-", label=f"Levy step (D.2), {b}")
            ax2.semilogy(orders, sk, color=c, marker=mk, ls="--", mfc="none", label=f"worst SK step (D.4), {b}")
    ax2.set_xlabel("polynomial degree n")
    ax2.set_ylabel("condition number")
    ax2.set_title("conditioning")
    ax2.legend(fontsize=6.5)
    tight_layout(fig, memoise=True)
    return memoise_passes(finished(fig))


def fig_pole_zero(panels, *, radius: float = 3.0, title: str = ""):
    """Pole-zero maps, model beside identified (Fig. 4.22 layout: one panel per channel).

    Parameters
    ----------
    panels : list of dict
        Each with ``title``, ``model_poles``, ``model_zeros``, ``fit_poles``, ``fit_zeros`` (complex arrays,
        rotor frequencies).
    radius : float
        Half-width of the plotted region, rotor frequencies (the right edge is at ``radius / 3``).
    title : str
        Figure title (none if empty).

    Returns
    -------
    matplotlib.figure.Figure
        Up to two panels per row, model (grey) and identified (red) poles ``x`` and zeros ``o``.
    """
    n = len(panels)
    cols = min(n, 2)
    rows = int(np.ceil(n / cols))
    fig, axes = new_figure(rows, cols, figsize=(5 * cols, 4.2 * rows), squeeze=False)
    for ax, p in zip(axes.ravel(), panels):

        def show(z, **kw):
            z = np.asarray(z)
            z = z[(np.abs(z.real) <= radius) & (np.abs(z.imag) <= radius)]
            ax.plot(z.real, z.imag, ls="none", **kw)

        show(p["model_poles"], marker="x", color="0.5", ms=8, label="model poles")
        show(p["model_zeros"], marker="o", mfc="none", color="0.5", ms=8, label="model zeros")
        show(p["fit_poles"], marker="x", color="C3", ms=6, mew=2, label="identified poles")
        show(p["fit_zeros"], marker="o", mfc="none", color="C3", ms=6, mew=1.5, label="identified zeros")
        ax.axvline(0, color="k", lw=0.6)
        ax.axhline(0, color="k", lw=0.3)
        ax.set_xlim(-radius, radius / 3)
        ax.set_ylim(-radius, radius)
        ax.set_title(p["title"], fontsize=9)
        ax.set_xlabel("Re s [ω_r]")
        ax.set_ylabel("Im s [ω_r]")
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    axes[0, 0].legend(fontsize=7, loc="lower left")
    if title:
        fig.suptitle(title, fontsize=10)
    tight_layout(fig, memoise=True)
    return memoise_passes(finished(fig))


def fig_E_1(omega, harmonics, measured, std, nominal, identified, *, title: str = ""):
    """Measured (dots), nominal (dashed) and identified (solid) uniform-flow g_nn (Fig. E.1).

    Parameters
    ----------
    omega : ndarray, shape (n_freq,)
        Measurement frequencies (rotor frequencies).
    harmonics : sequence of int
        Harmonics ``n`` of the rows (``n_h`` of them).
    measured, std : ndarray, shape (n_h, n_freq)
        Measured ``g_nn`` (complex, NaN where not measured) and its standard deviation (error bars; ``std``
        may be None).
    nominal, identified : callable
        ``f(omega_dense) -> (n_h, n_dense)`` model transfer functions at xi_0 and xi.
    title : str
        Figure title (none if empty).

    Returns
    -------
    matplotlib.figure.Figure
        One row per harmonic: magnitude (left) and phase in deg (right) against frequency in rotor frequencies.
    """
    n_h = len(harmonics)
    fig, axes = new_figure(n_h, 2, figsize=(10, 2.3 * n_h), squeeze=False, sharex=True)
    wd = np.linspace(min(omega.min(), -0.05), omega.max(), 800)
    gn, gi = nominal(wd), identified(wd)
    for k, n in enumerate(harmonics):
        am, ap = axes[k]
        am.errorbar(
            omega,
            np.abs(measured[k]),
            yerr=None if std is None else std[k],
            fmt="o",
            ms=3,
            color="C3",
            label="measured",
        )
        am.plot(wd, np.abs(gn[k]), "k--", lw=1, label="nominal ξ0")
        am.plot(wd, np.abs(gi[k]), "C0-", lw=1.3, label="identified ξ")
        am.set_ylabel(f"|g_{n}{n}|")
        ap.plot(omega, np.degrees(np.angle(measured[k])), "o", ms=3, color="C3")
        ap.plot(wd, np.degrees(np.angle(gn[k])), "k--", lw=1)
        ap.plot(wd, np.degrees(np.angle(gi[k])), "C0-", lw=1.3)
        phase_axis(ap, 185.0, f"∠g_{n}{n} [deg]")
    axes[0, 0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("frequency [ω_r]")
    if title:
        fig.suptitle(title, fontsize=10)
    tight_layout(fig, memoise=True)
    return memoise_passes(finished(fig))
