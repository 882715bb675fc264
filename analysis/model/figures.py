"""Model figures and tables of thesis Chapters 3–5 (Figs. 3.2–3.8, 4.7–4.11, 5.1; Tables 3.2, 4.1).

Data and drawing are split: every ``*_data()`` function returns arrays or DataFrames computed from the
model objects (:class:`~analysis.model.Compressor`, :class:`~analysis.model.LinearModel`,
:class:`~analysis.model.SteadyState`, :class:`~analysis.model.sweeps.Sweep`, ...), and the matching
``*_plot()`` draws them on a new :class:`matplotlib.figure.Figure` (:mod:`analysis.report.plots`: no pyplot
state, no GUI backend) which it returns. Units: flow coefficients and pressures nondimensional (``phi = c_x / u_w``, pressures
over ``rho u_w^2``), eigenvalues and zeros in rotor frequencies ``omega_r`` (nondimensional time
``tau = t u_w / r``), angles around the annulus in degrees, positive in the direction of rotor rotation.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Mapping, Sequence

import numpy as np
import pandas as pd

from analysis import fourier
from analysis.model.compressor import Compressor
from analysis.model.distortion import Distortion
from analysis.model.linear import LinearModel, Mode
from analysis.model.stall import StallPoint
from analysis.model.steady import SteadyState
from analysis.model.sweeps import SpeedLine, Sweep

if TYPE_CHECKING:  # drawing imports matplotlib on first use: the table and record functions (and the jobs that
    # only write tables, ~1.5 s of import each) do without it
    from matplotlib.figure import Figure

__all__ = [
    "characteristics_data",
    "characteristics_plot",
    "eigenvalue_map_data",
    "eigenvalue_map_plot",
    "normalised_mode",
    "mode_shapes_data",
    "mode_shapes_plot",
    "extent_sweep_plot",
    "zero_sweep_plot",
    "travelling_wave_data",
    "travelling_wave_plot",
    "slope_data",
    "slope_plot",
    "pole_zero_data",
    "pole_zero_plot",
    "speed_line_plot",
    "table_3_2",
    "table_4_1",
    "thesis_comparison",
    "stall_point_record",
    "read_stall_points",
]

_OMEGA = r"$\omega_r$"
_COLORS = {"uniform": "0.35", "d08": "tab:blue", "d19": "tab:red"}


# ---------------------------------------------------------------------------- helpers
def _plots():
    """:mod:`analysis.report.plots`, imported when a figure is first drawn (it imports matplotlib)."""
    from analysis.report import plots

    return plots


def _shade_distortion(ax, distortion: Distortion | None, label: str | None = "distorted sector") -> None:
    """Shade the blocked sector of a square distortion on an axis in degrees (wraps around 360°)."""
    if distortion is None or distortion.is_uniform or distortion.shape != "square":
        return
    _plots().shade_sector(
        ax, distortion.center_deg - distortion.extent_deg / 2.0, distortion.extent_deg, color="0.9", label=label
    )


def _eigenpair_vector(lin: LinearModel, mode: Mode) -> np.ndarray:
    """The eigenvector of ``mode`` for ``mode.eigenvalue`` (conjugated if it belongs to the conjugate)."""
    v = np.asarray(mode.eigenvector, dtype=complex)
    lam = mode.eigenvalue
    scale = np.linalg.norm(lin.A, 1) * np.linalg.norm(v)
    if np.linalg.norm(lin.A @ v - lam * v) <= 1e-8 * scale:
        return v
    if np.linalg.norm(lin.A @ v.conj() - lam * v.conj()) <= 1e-8 * scale:
        return v.conj()
    raise ValueError(f"mode {mode.number}: its eigenvector does not belong to eigenvalue {lam:.4g} or its conjugate")


def _numbered(lin: LinearModel, numbers: Sequence[int], radius: float | None = None) -> list[Mode]:
    modes = {m.number: m for m in lin.modes(radius=radius) if m.number >= 0}
    missing = [n for n in numbers if n not in modes]
    if missing:
        raise ValueError(f"modes {missing} were not found (numbered modes: {sorted(modes)})")
    return [modes[n] for n in numbers]


def _complex_plane(ax, extent: float, right: float, title: str) -> None:
    """Square-aspect complex plane ``[-extent, right*extent] x [-extent, extent]`` in rotor frequencies."""
    ax.set_xlim(-extent, right * extent)
    ax.set_ylim(-extent, extent)
    ax.set_aspect("equal")
    _plots().finish_axes(
        ax, f"real part [{_OMEGA}]", f"imaginary part [{_OMEGA}]  (> 0: co-rotating)", title, legend="lower left"
    )


def _fmt_complex(z: complex, digits: int = 3) -> str:
    sign = "+" if z.imag >= 0 else "-"
    return f"{z.real:.{digits}f} {sign} {abs(z.imag):.{digits}f}i"


# ---------------------------------------------------------------------------- Fig. 3.2
def characteristics_data(
    compressor: Compressor, flow_range: Sequence[float] = (0.30, 0.75), n_points: int = 226
) -> pd.DataFrame:
    """Pressure rise characteristics of Table 3.2 on a flow grid (Fig. 3.2).

    Parameters
    ----------
    compressor : Compressor
    flow_range : (float, float)
        Flow coefficients ``phi`` plotted.
    n_points : int

    Returns
    -------
    DataFrame
        Columns ``phi``, ``psi`` (total-to-static), ``psi_i`` (isentropic), ``dpsi_dphi``, ``dpsi_dgamma``
        (per radian of AGV deflection) and ``measured`` (inside the measured range of the characteristic).
    """
    phi = np.linspace(float(flow_range[0]), float(flow_range[1]), int(n_points))
    lo, hi = compressor.measured_range
    return pd.DataFrame(
        {
            "phi": phi,
            "psi": compressor.psi(phi),
            "psi_i": compressor.psi_i(phi),
            "dpsi_dphi": compressor.dpsi_dphi(phi),
            "dpsi_dgamma": compressor.dpsi_dgamma(phi),
            "measured": (phi >= lo) & (phi <= hi),
        }
    )


def characteristics_plot(data: pd.DataFrame, measured_range: Sequence[float], title: str = "") -> Figure:
    """Draw ``psi``, ``psi_i`` (top) and ``d psi / d gamma`` (bottom) versus ``phi``; solid inside the measured
    range, dashed where extrapolated; the measured range shaded.

    Parameters
    ----------
    data : DataFrame
        From :func:`characteristics_data` (columns ``phi``, ``psi``, ``psi_i``, ``dpsi_dgamma``, ``measured``).
    measured_range : (float, float)
        Flow coefficients of the measured characteristic (:attr:`Compressor.measured_range`), shaded.
    title : str
        Title; empty = the Fig. 3.2 caption.

    Returns
    -------
    Figure
    """
    fig, (top, bottom) = _plots().new_figure(
        2, 1, figsize=(6.4, 6.4), sharex=True, gridspec_kw={"height_ratios": [2, 1]}
    )
    inside = data["measured"].to_numpy()
    for ax, cols in (
        (top, (("psi", r"$\psi$ (total-to-static)", "k"), ("psi_i", r"$\psi_i$ (isentropic)", "tab:blue"))),
        (bottom, (("dpsi_dgamma", r"$\partial\psi/\partial\gamma$ [1/rad]", "tab:green"),)),
    ):
        ax.axvspan(*measured_range, color="0.92", zorder=0, label="measured range (Haynes)")
        for col, label, color in cols:
            y = data[col].to_numpy()
            ax.plot(data["phi"], np.where(inside, y, np.nan), color=color, lw=1.8, label=label)
            ax.plot(data["phi"], np.where(inside, np.nan, y), color=color, lw=1.2, ls="--")
        _plots().finish_axes(ax)
    top.set_ylabel(r"pressure rise $/\rho u_w^2$")
    bottom.set_ylabel(r"$\partial\psi/\partial\gamma$ [1/rad]")
    bottom.set_xlabel(r"flow coefficient $\phi = c_x/u_w$")
    top.set_title(
        title
        or "Fig. 3.2 — Three-stage compressor pressure rise characteristics\n"
        "(dashed: extrapolated outside the measured range)",
        fontsize=10,
    )
    return _plots().finished(fig)


# ---------------------------------------------------------------------------- Figs. 3.3 / 4.9
def eigenvalue_map_data(lin: LinearModel, radius: float = 1.5) -> pd.DataFrame:
    """Eigenvalues of ``A`` with ``|lambda| < radius`` and the mode numbers of §3.6 (Figs. 3.3, 4.9).

    Parameters
    ----------
    lin : LinearModel
        The state space (normally at the stall point).
    radius : float
        Only eigenvalues with ``|lambda| < radius`` (rotor frequencies).

    Returns
    -------
    DataFrame
        Columns ``real``, ``imag`` (rotor frequencies) and ``mode`` (0 = surge-like, 1, 2, ... for the
        numbered modes' co-rotating representatives; -1 for the others and for conjugates).
    """
    w = lin.eigenvalues()
    w = w[np.abs(w) < radius]
    numbers = np.full(w.size, -1)
    for m in lin.modes(radius=radius):
        if 0 <= m.number:
            k = int(np.argmin(np.abs(w - m.eigenvalue)))
            numbers[k] = m.number
    return pd.DataFrame({"real": w.real, "imag": w.imag, "mode": numbers})


def eigenvalue_map_plot(data: pd.DataFrame, radius: float = 1.5, title: str = "", max_number: int = 3) -> Figure:
    """Draw the eigenvalue map with the mode numbers ``0..max_number`` to the left of their eigenvalues.

    The legend and the box of eigenvalues sit in a column to the right of the axes, so no eigenvalue inside
    ``|lambda| < radius`` is hidden (the thesis's Fig. 3.3 has the bare map with the numbers).

    Parameters
    ----------
    data : DataFrame
        From :func:`eigenvalue_map_data` (columns ``real``, ``imag``, ``mode``).
    radius : float
        Radius of the dotted left-half-plane circle and of the axes, rotor frequencies.
    title : str
        Title; empty = "Eigenvalues of the marginally stable system".
    max_number : int
        Highest mode number written beside its eigenvalue and listed in the box.

    Returns
    -------
    Figure
    """
    fig, ax = _plots().new_figure(figsize=(6.4, 6.0))
    t = np.linspace(0.5 * np.pi, 1.5 * np.pi, 200)
    ax.plot(
        radius * np.cos(t),
        radius * np.sin(t),
        color="0.75",
        lw=0.8,
        ls=":",
        label=rf"$|\lambda| = {radius:g}$ {_OMEGA}",
    )
    ax.axvline(0, color="k", lw=0.8)
    ax.axhline(0, color="0.6", lw=0.5)
    ax.plot(data["real"], data["imag"], "x", color="tab:red", ms=8, mew=1.6, label="eigenvalues")
    for row in data.itertuples():
        if 0 <= row.mode <= max_number:
            ax.annotate(
                str(row.mode),
                (row.real, row.imag),
                xytext=(-14, 0),
                textcoords="offset points",
                ha="right",
                va="center",
                fontsize=12,
                fontweight="bold",
            )
    listing = "\n".join(
        rf"$\lambda_{row.mode}$ = {_fmt_complex(complex(row.real, row.imag))}"
        for row in data[(data["mode"] >= 0) & (data["mode"] <= max_number)].sort_values("mode").itertuples()
    )
    _complex_plane(ax, radius, 0.25, title or "Eigenvalues of the marginally stable system")
    # outside the data: legend top right of the axes, the numbered eigenvalues below it
    ax.legend(loc="upper left", bbox_to_anchor=(1.04, 1.0), borderaxespad=0.0, fontsize=8)
    if listing:
        ax.text(
            1.04,
            0.0,
            "numbered modes\n(conjugates below the axis)\n" + listing,
            transform=ax.transAxes,
            ha="left",
            va="bottom",
            fontsize=8,
            bbox={"boxstyle": "round", "fc": "white", "ec": "0.7"},
        )
    return fig  # not frozen: the equal aspect places the axes at draw time


# ---------------------------------------------------------------------------- Figs. 3.4–3.6
def normalised_mode(lin: LinearModel, mode: Mode) -> np.ndarray:
    """Eigenvector of ``mode`` scaled as in Figs. 3.4–3.6.

    The largest of the plenum-pressure perturbation and the harmonic magnitudes
    ``h_n = sqrt(|v_cn|^2 + |v_sn|^2)`` is normalised to 1 and the phase is set so that the largest flow
    coefficient is real and positive (the mode shape "at time zero", §3.6).

    Parameters
    ----------
    lin : LinearModel
        The state space the mode belongs to.
    mode : Mode
        One of ``lin.modes()``; its eigenvector is taken for ``mode.eigenvalue`` (conjugated if need be).

    Returns
    -------
    ndarray, complex, shape (n_states,)
    """
    v = _eigenpair_vector(lin, mode)
    content = lin.harmonic_content(v)[:, 0]
    phi = v[: fourier.n_coefficients(lin.n_harmonics)]
    k = int(np.argmax(np.abs(phi)))
    return v * (np.conj(phi[k]) / abs(phi[k])) / content.max()


def mode_shapes_data(
    lin: LinearModel, numbers: Sequence[int] = (0, 1, 2, 3), n_theta: int = 361, n_harmonics_shown: int = 6
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Mode shapes ``delta phi(theta)`` at the compressor face and harmonic contributions (Figs. 3.4–3.6).

    Parameters
    ----------
    lin : LinearModel
    numbers : sequence of int
        Mode numbers (§3.6), in plotting order.
    n_theta : int
        Angles from 0° to 360°.
    n_harmonics_shown : int
        Harmonics ``0..n_harmonics_shown`` in the contribution bars (after ``p``).

    Returns
    -------
    shapes : DataFrame
        Columns ``mode``, ``eigenvalue_real``, ``eigenvalue_imag``, ``theta_deg``, ``real``, ``imag``.
    content : DataFrame
        Columns ``mode``, ``component`` (``"p"`` = plenum pressure ``delta p_s5``, then ``"0"``, ``"1"``, ...)
        and ``contribution`` (largest = 1).
    """
    theta_deg = np.linspace(0.0, 360.0, int(n_theta))
    theta = np.deg2rad(theta_deg)
    N = lin.n_harmonics
    shapes, content = [], []
    for mode in _numbered(lin, numbers):
        v = normalised_mode(lin, mode)
        phi = v[: fourier.n_coefficients(N)]
        shapes.append(
            pd.DataFrame(
                {
                    "mode": mode.number,
                    "eigenvalue_real": mode.eigenvalue.real,
                    "eigenvalue_imag": mode.eigenvalue.imag,
                    "theta_deg": theta_deg,
                    "real": fourier.synthesize(phi.real, theta),
                    "imag": fourier.synthesize(phi.imag, theta),
                }
            )
        )
        c = lin.harmonic_content(v)[:, 0]
        shown = min(int(n_harmonics_shown), N)
        content.append(
            pd.DataFrame(
                {
                    "mode": mode.number,
                    "component": ["p"] + [str(n) for n in range(shown + 1)],
                    "contribution": c[: shown + 2] / c.max(),
                }
            )
        )
    return pd.concat(shapes, ignore_index=True), pd.concat(content, ignore_index=True)


def mode_shapes_plot(
    shapes: pd.DataFrame, content: pd.DataFrame, distortion: Distortion | None = None, title: str = ""
) -> Figure:
    """Mode shapes (left; solid real, dashed imaginary part) and harmonic contribution bars (right).

    Parameters
    ----------
    shapes, content : DataFrame
        The two tables of :func:`mode_shapes_data`; one row of panels per mode, in their order.
    distortion : Distortion, optional
        Its blocked sector is shaded on the shapes (square distortions only).
    title : str
        Figure title (e.g. the Fig. 3.4 caption).

    Returns
    -------
    Figure
    """
    numbers = list(dict.fromkeys(shapes["mode"]))
    fig, axes = _plots().new_figure(
        len(numbers), 2, figsize=(8.8, 2.1 * len(numbers) + 0.8), gridspec_kw={"width_ratios": [2.2, 1]}, squeeze=False
    )
    for row, n in zip(axes, numbers):
        s = shapes[shapes["mode"] == n]
        c = content[content["mode"] == n]
        lam = complex(s["eigenvalue_real"].iloc[0], s["eigenvalue_imag"].iloc[0])
        left, right = row
        _shade_distortion(left, distortion, label=None)
        left.plot(s["theta_deg"], s["real"], "k-", lw=1.5, label="real part")
        left.plot(s["theta_deg"], s["imag"], "k--", lw=1.2, label="imaginary part")
        left.axhline(0, color="0.6", lw=0.5)
        _plots().degrees_axis(left, label=None)
        left.set_ylabel(r"$\delta\phi$ (normalised)")
        left.set_title(rf"mode {n}: $\lambda$ = {_fmt_complex(lam)} {_OMEGA}", fontsize=9)
        right.bar(c["component"], c["contribution"], color="0.4")
        right.set_ylim(0, 1.1)
        right.set_ylabel("relative strength")
        right.set_title(f"harmonic contribution, mode {n}", fontsize=9)
    axes[0, 0].legend(loc="upper right", fontsize=7)
    axes[-1, 0].set_xlabel(
        r"$\theta$ [deg] (shaded: distorted sector)"
        if distortion is not None and not distortion.is_uniform
        else r"$\theta$ [deg]"
    )
    axes[-1, 1].set_xlabel("harmonic (p = plenum pressure $\\delta p_s^{(5)}$)")
    fig.suptitle(title, fontsize=10)
    _plots().tight_layout(fig)  # fig.tight_layout with each axis's ticks located once
    return _plots().finished(fig)


# ---------------------------------------------------------------------------- Figs. 3.7, 3.8
def extent_sweep_plot(sweep: Sweep, title: str = "") -> Figure:
    """Real parts of the most unstable pole and of the dominant zero of ``g_11`` versus extent (Fig. 3.7).

    Parameters
    ----------
    sweep : Sweep
        An extent sweep (:func:`analysis.model.sweeps.extent_sweep`; ``values`` in deg); the unstable range,
        the pole's maximum and the zero's crossings are marked.
    title : str
        Axes title.

    Returns
    -------
    Figure
    """
    fig, ax = _plots().new_figure(figsize=(6.6, 4.4))
    order = np.argsort(sweep.values)
    x = sweep.values[order]
    pole, zero = sweep.pole.real[order], sweep.zero.real[order]
    ax.axhline(0, color="k", lw=0.8)
    ax.plot(x, pole, "-", color="tab:red", lw=1.8, label="most unstable pole")
    ax.plot(x, zero, "--", color="tab:blue", lw=1.8, label=r"dominant zero of $g_{11}$")
    pc, zc = sweep.crossings("pole"), sweep.crossings("zero")
    if pc.size >= 2:
        ax.axvspan(pc[0], pc[-1], color="tab:red", alpha=0.08, label=f"unstable: {pc[0]:.0f}°–{pc[-1]:.0f}°")
    x_max, re_max = sweep.maximum("pole")
    ax.plot(x_max, re_max, "o", color="tab:red", ms=5, label=f"max {re_max:.4f} {_OMEGA} at {x_max:.0f}°")
    if zc.size:
        ax.plot(
            zc,
            np.zeros_like(zc),
            "s",
            color="tab:blue",
            ms=5,
            mfc="none",
            label="zero crosses at " + ", ".join(f"{v:.0f}°" for v in zc),
        )
    ax.set_xlim(0, 360)
    ax.set_xticks(np.arange(0, 361, 45))
    _plots().finish_axes(ax, "distortion extent [deg]", f"real part [{_OMEGA}]", title)
    return _plots().finished(fig)


def zero_sweep_plot(
    sweeps: Mapping[str, Sweep], stall_flows: Mapping[str, float] | None = None, title: str = ""
) -> Figure:
    """Real part of the dominant zero of ``g_11`` versus mean flow for several distortions (Fig. 3.8).

    Parameters
    ----------
    sweeps : mapping of str to Sweep
        Mean-flow sweeps by distortion name (colours by name: ``uniform``, ``d08``, ``d19``); the legend says
        below which flow each zero is non-minimum phase.
    stall_flows : mapping of str to float, optional
        Model stall flow coefficients by the same names, drawn as dotted verticals.
    title : str
        Axes title.

    Returns
    -------
    Figure
    """
    fig, ax = _plots().new_figure(figsize=(6.6, 4.4))
    ax.axhline(0, color="k", lw=0.8)
    for name, sw in sweeps.items():
        order = np.argsort(sw.values)
        color = _COLORS.get(name)
        cross = sw.crossings("zero")
        extra = (
            f" (NMP for $\\phi$ < {cross[-1]:.3f})"
            if cross.size
            else " (NMP over the whole range)"
            if np.all(sw.zero.real > 0)
            else ""
        )
        ax.plot(sw.values[order], sw.zero.real[order], "-", color=color, lw=1.8, label=f"{sw.label}{extra}")
        if stall_flows and name in stall_flows:
            ax.axvline(stall_flows[name], color=color, lw=0.8, ls=":")
    _plots().finish_axes(
        ax,
        r"mean flow coefficient $\tilde\phi_{s0}$ (dotted: model stall points)",
        f"real part of dominant zero [{_OMEGA}]",
        title,
    )
    return _plots().finished(fig)


# ---------------------------------------------------------------------------- Figs. 4.10, 4.11
def travelling_wave_data(
    lin: LinearModel, number: int = 1, n_snapshots: int = 5, n_theta: int = 361, station: str = "measurement"
) -> pd.DataFrame:
    """Velocity perturbation of one mode at equally spaced times over a period, and its envelope (Fig. 4.10).

    Thesis Eq. 4.7: with only mode ``number`` excited (eigenvector ``v``, eigenvalue ``lambda``),
    ``delta phi(theta, tau) = Re[w(theta) exp(i Im(lambda) tau)]`` where ``w(theta)`` is the series with the
    eigenvector's flow coefficients; the envelope is ``|w(theta)|``. Snapshots are at
    ``tau_k = k T / n_snapshots``, ``T = 2 pi / Im(lambda)``; the growth ``exp(Re(lambda) tau)`` is
    omitted (the mode is neutral at the stall point). Normalised to a maximum envelope of 1.

    Parameters
    ----------
    lin : LinearModel
    number : int
        Mode number (§3.6); 1 = the neutral first mode at the stall point.
    n_snapshots, n_theta : int
    station : {"measurement", "face"}
        ``"measurement"``: flow at the hot-wire station ``x_m`` (``C v``, harmonics decayed by
        ``exp(n x_m)``); ``"face"``: flow at the compressor face (the state ``delta phi^(3)``).

    Returns
    -------
    DataFrame
        Columns ``theta_deg``, ``snapshot_0`` .. ``snapshot_{n-1}``, ``envelope`` (at ``station``) and
        ``envelope_face`` (at the compressor face, same normalisation).
    """
    if station not in ("measurement", "face"):
        raise ValueError(f"station must be 'measurement' or 'face'; got {station!r}")
    (mode,) = _numbered(lin, [number])
    v = _eigenpair_vector(lin, mode)
    m = fourier.n_coefficients(lin.n_harmonics)
    face = v[:m]
    coeffs = lin.C @ v if station == "measurement" else face
    theta_deg = np.linspace(0.0, 360.0, int(n_theta))
    theta = np.deg2rad(theta_deg)
    w = fourier.synthesize(coeffs.real, theta) + 1j * fourier.synthesize(coeffs.imag, theta)
    w_face = fourier.synthesize(face.real, theta) + 1j * fourier.synthesize(face.imag, theta)
    scale = np.abs(w).max()
    k = int(np.argmax(np.abs(w)))
    w, w_face = w * np.conj(w[k]) / abs(w[k]) / scale, w_face * np.conj(w[k]) / abs(w[k]) / scale
    omega = mode.eigenvalue.imag
    out = {"theta_deg": theta_deg}
    for j in range(int(n_snapshots)):
        tau = 2.0 * np.pi * j / (n_snapshots * omega)
        out[f"snapshot_{j}"] = np.real(w * np.exp(1j * omega * tau))
    out["envelope"] = np.abs(w)
    out["envelope_face"] = np.abs(w_face)
    df = pd.DataFrame(out)
    df.attrs.update(
        eigenvalue=mode.eigenvalue, station=station, x=lin.steady.compressor.x_m if station == "measurement" else 0.0
    )
    return df


def travelling_wave_plot(data: pd.DataFrame, distortion: Distortion | None = None, title: str = "") -> Figure:
    """Draw the snapshots (thin lines) and the envelope (thick, ±) around the annulus (Fig. 4.10).

    Parameters
    ----------
    data : DataFrame
        From :func:`travelling_wave_data` (its ``attrs`` give the eigenvalue, station and ``x`` of the note).
    distortion : Distortion, optional
        Its blocked sector is shaded.
    title : str
        Axes title.

    Returns
    -------
    Figure
    """
    fig, ax = _plots().new_figure(figsize=(6.8, 4.4))
    _shade_distortion(ax, distortion)
    snaps = [c for c in data.columns if c.startswith("snapshot_")]
    omega = data.attrs.get("eigenvalue", complex(np.nan, np.nan)).imag
    for j, col in enumerate(snaps):
        ax.plot(data["theta_deg"], data[col], lw=1.0, color=f"C{j}", label=rf"$\tau$ = {j}T/{len(snaps)}")
    for sgn in (1, -1):
        ax.plot(data["theta_deg"], sgn * data["envelope"], "k-", lw=2.0, label="envelope" if sgn == 1 else None)
    ax.axhline(0, color="0.6", lw=0.5)
    _plots().degrees_axis(ax)
    ax.set_ylabel(r"$\delta\phi$ (normalised)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper center", fontsize=7, ncol=4)
    ax.set_ylim(-1.15, 1.45)
    station = data.attrs.get("station", "measurement")
    where = f"at $x_m$ = {data.attrs.get('x', np.nan):g}" if station == "measurement" else "at the compressor face"
    _plots().axes_note(
        ax, rf"flow {where}; $\omega_1$ = {omega:.3f} {_OMEGA}, period T = {2 * np.pi / omega:.1f} rotor radians"
    )
    ax.set_title(title, fontsize=10)
    return _plots().finished(fig)


def slope_data(steady: SteadyState, n_theta: int = 361) -> pd.DataFrame:
    """Local characteristic slope ``d psi / d phi`` at ``phi_s(theta)`` around the annulus (Fig. 4.11).

    Parameters
    ----------
    steady : SteadyState
        The steady operating point.
    n_theta : int
        Angles from 0° to 360° inclusive.

    Returns
    -------
    DataFrame
        Columns ``theta_deg``, ``phi`` (steady flow at the compressor face) and ``slope``.
    """
    theta_deg = np.linspace(0.0, 360.0, int(n_theta))
    theta = np.deg2rad(theta_deg)
    return pd.DataFrame({"theta_deg": theta_deg, "phi": steady.flow_at(theta), "slope": steady.slope_at(theta)})


def slope_plot(
    data: pd.DataFrame, distortion: Distortion | None = None, envelope: pd.DataFrame | None = None, title: str = ""
) -> Figure:
    """Draw the slope around the annulus; optionally the Fig. 4.10 envelope on a second axis.

    Parameters
    ----------
    data : DataFrame
        From :func:`slope_data` (columns ``theta_deg``, ``slope``).
    distortion : Distortion, optional
        Its blocked sector is shaded.
    envelope : DataFrame, optional
        From :func:`travelling_wave_data` (columns ``theta_deg``, ``envelope``), dashed on a right-hand axis.
    title : str
        Axes title.

    Returns
    -------
    Figure
    """
    fig, ax = _plots().new_figure(figsize=(6.8, 4.4))
    _shade_distortion(ax, distortion)
    ax.plot(data["theta_deg"], data["slope"], "k-", lw=1.8, label=r"$\partial\psi/\partial\phi$ at $\phi_s(\theta)$")
    ax.axhline(0, color="k", lw=0.8)
    _plots().degrees_axis(ax)
    ax.set_ylabel(r"slope $\partial\psi/\partial\phi$")
    ax.grid(alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    if envelope is not None:
        ax2 = ax.twinx()
        (line,) = ax2.plot(
            envelope["theta_deg"],
            envelope["envelope"],
            "--",
            color="tab:red",
            lw=1.2,
            label="first-mode envelope (Fig. 4.10)",
        )
        ax2.set_ylabel("envelope (normalised)", color="tab:red")
        ax2.set_ylim(0, 1.6)
        handles.append(line)
        labels.append(line.get_label())
    ax.legend(handles, labels, loc="lower right", fontsize=8)
    ax.set_title(title, fontsize=10)
    return _plots().finished(fig)


# ---------------------------------------------------------------------------- Fig. 5.1
def pole_zero_data(lin: LinearModel, harmonics: Sequence[int] = (0, 1, 2, 3), radius: float = 3.5) -> pd.DataFrame:
    """Poles and MIMO transmission zeros (AGV harmonics -> measured flow harmonics) within ``radius`` (Fig. 5.1).

    Parameters
    ----------
    lin : LinearModel
        The state space (Fig. 5.1: at ``phi_stall (1 + offset)``, config ``figures.pole_zero_offset``).
    harmonics : sequence of int
        Harmonics of the square system (:meth:`LinearModel.transmission_zeros`).
    radius : float
        Only poles and zeros with ``|z| <= radius`` (rotor frequencies).

    Returns
    -------
    DataFrame
        Columns ``kind`` (``"pole"``/``"zero"``), ``real``, ``imag`` (rotor frequencies).
    """
    poles = lin.eigenvalues()
    zeros = lin.transmission_zeros(tuple(harmonics))
    poles, zeros = poles[np.abs(poles) <= radius], zeros[np.abs(zeros) <= radius]
    return pd.DataFrame(
        {
            "kind": ["pole"] * poles.size + ["zero"] * zeros.size,
            "real": np.concatenate([poles.real, zeros.real]),
            "imag": np.concatenate([poles.imag, zeros.imag]),
        }
    )


def pole_zero_plot(data: pd.DataFrame, radii: Sequence[float] = (2.0, 3.0), title: str = "") -> Figure:
    """Draw poles (x) and zeros (o) with left-half-plane semicircles of the given radii.

    Parameters
    ----------
    data : DataFrame
        From :func:`pole_zero_data` (columns ``kind``, ``real``, ``imag``).
    radii : sequence of float
        Radii of the dashed semicircles, rotor frequencies; the axes reach past the largest and every point.
    title : str
        Axes title.

    Returns
    -------
    Figure
    """
    fig, ax = _plots().new_figure(figsize=(6.0, 6.6))
    t = np.linspace(0.5 * np.pi, 1.5 * np.pi, 300)
    for r in radii:
        ax.plot(r * np.cos(t), r * np.sin(t), color="0.5", lw=0.9, ls="--")
        ax.annotate(
            rf"{r:g} {_OMEGA}",
            (-r * np.cos(np.pi / 4), r * np.sin(np.pi / 4)),
            fontsize=8,
            color="0.4",
            xytext=(-4, 4),
            textcoords="offset points",
            ha="right",
        )
    ax.axvline(0, color="k", lw=0.8)
    ax.axhline(0, color="0.6", lw=0.5)
    p, z = data[data["kind"] == "pole"], data[data["kind"] == "zero"]
    ax.plot(p["real"], p["imag"], "x", color="tab:red", ms=7, mew=1.5, label=f"poles ({len(p)})")
    ax.plot(
        z["real"], z["imag"], "o", color="tab:blue", ms=6, mfc="none", mew=1.2, label=f"transmission zeros ({len(z)})"
    )
    rmax = max(max(radii) * 1.1, float(np.hypot(data["real"], data["imag"]).max()) if len(data) else 0.0)
    _complex_plane(ax, rmax, 0.35, title)
    return _plots().finished(fig)


# ---------------------------------------------------------------------------- Figs. 4.7, 4.8
def speed_line_plot(lines: Mapping[str, SpeedLine], measured: pd.DataFrame | None = None, title: str = "") -> Figure:
    """Model speed lines: pressure rise versus mean flow, stable branch solid, below stall dotted.

    Parameters
    ----------
    lines : mapping of SpeedLine
        E.g. ``{"uniform": ..., "d19": ...}``; colours by name.
    measured : DataFrame, optional
        Measured points with columns ``mean_flow`` and ``pressure_rise`` (and optional ``label``).
    title : str
        Axes title.

    Returns
    -------
    Figure
        Solid the area-averaged, dashed the mass-averaged inlet total pressure (not for uniform flow); circles
        the peak pressure rise of the stable branch, triangles the stall points.
    """
    fig, ax = _plots().new_figure(figsize=(6.6, 4.6))
    for name, line in lines.items():
        color = _COLORS.get(name, None)
        st = line.stable
        for values, ls, avg in ((line.pressure_rise_area, "-", "area"), (line.pressure_rise_mass, "--", "mass")):
            if name == "uniform" and avg == "mass":
                continue  # identical to the area average in uniform flow
            lab = f"{line.label}" + ("" if name == "uniform" else f", {avg}-averaged $p_t^{{(1)}}$")
            ax.plot(line.mean_flow[st], values[st], ls, color=color, lw=1.6, label=lab)
            ax.plot(line.mean_flow[~st], values[~st], ":", color=color, lw=1.0)
        ax.plot(*line.peak_area, "o", color=color, ms=5)
        ax.plot(
            line.stall_flow,
            np.interp(line.stall_flow, line.mean_flow, line.pressure_rise_area),
            "v",
            color=color,
            ms=7,
            mfc="none",
        )
    ax.plot([], [], "kv", mfc="none", label="stall point (model)")
    ax.plot([], [], "ko", ms=5, label="peak pressure rise, stable branch")
    ax.plot([], [], "k:", lw=1.0, label="below stall (unstable)")
    if measured is not None and len(measured):
        ax.plot(measured["mean_flow"], measured["pressure_rise"], "ks", ms=4, mfc="none", label="measured")
    _plots().finish_axes(
        ax,
        r"mean flow coefficient $\tilde\phi_{s0}$",
        r"pressure rise $(p_s^{(5)} - \langle p_t^{(1)}\rangle)/\rho u_w^2$",
        title,
        legend="lower left",
        legend_size=7,
    )
    return _plots().finished(fig)


# ---------------------------------------------------------------------------- tables
def table_3_2(compressor: Compressor) -> pd.DataFrame:
    """Table 3.2: the compressor's model parameters and characteristics (from the Compressor object).

    Parameters
    ----------
    compressor : Compressor
        Its :meth:`~Compressor.parameter_table` rows and characteristic polynomials.

    Returns
    -------
    DataFrame
        Columns ``group``, ``symbol``, ``description``, ``value`` (characteristics as polynomial strings).
    """
    rows = [
        ("geometry" if sym not in ("r", "tau_f") else "losses", sym, desc, value)
        for sym, desc, value in compressor.parameter_table()
    ]

    def poly(coeffs):
        deg = len(coeffs) - 1
        terms = []
        for k, c in enumerate(coeffs):
            p = deg - k
            mono = "" if p == 0 else ("phi" if p == 1 else f"phi^{p}")
            terms.append(f"{c:+g}" + (f" {mono}" if mono else ""))
        return " ".join(terms).lstrip("+")

    rows += [
        ("characteristics", "psi", "total-to-static pressure rise", poly(compressor.psi_coeffs)),
        ("characteristics", "psi_i", "isentropic pressure rise", poly(compressor.psi_i_coeffs)),
        ("characteristics", "dpsi/dgamma", "AGV sensitivity [1/rad]", poly(compressor.dpsi_dgamma_coeffs)),
        (
            "characteristics",
            "measured range",
            "phi range of the measured characteristic",
            "{:g} < phi < {:g}".format(*compressor.measured_range),
        ),
    ]
    return pd.DataFrame(rows, columns=["group", "symbol", "description", "value"])


def table_4_1(
    stall_flows: Mapping[str, float],
    labels: Mapping[str, str],
    experiment: Mapping[str, float],
    reference: str = "uniform",
) -> pd.DataFrame:
    """Table 4.1: open-loop stalling flow coefficients, model (stallscope) and experiment (thesis values).

    Parameters
    ----------
    stall_flows : mapping name -> float
        Model stall points (XHG, computed).
    labels : mapping name -> str
        Row labels.
    experiment : mapping name -> float
        Measured stall points as printed in thesis Table 4.1 (reference data, not computed).
    reference : str
        Uniform-flow entry; percentages are relative to it (model to model, experiment to experiment).

    Returns
    -------
    DataFrame
    """
    rows = []
    for name, phi in stall_flows.items():
        exp = experiment.get(name, np.nan)
        rows.append(
            {
                "distortion": labels.get(name, name),
                "phi_stall_xhg_stallscope": phi,
                "increase_pct_stallscope": 100.0 * (phi / stall_flows[reference] - 1.0),
                "phi_stall_experiment_thesis": exp,
                "increase_pct_experiment_thesis": 100.0 * (exp / experiment[reference] - 1.0)
                if reference in experiment
                else np.nan,
            }
        )
    return pd.DataFrame(rows)


def thesis_comparison(rows: Sequence[tuple[str, float, float]]) -> pd.DataFrame:
    """Thesis-versus-stallscope table: ``(quantity, thesis, stallscope)`` rows, with the difference.

    Parameters
    ----------
    rows : sequence of (str, float, float)
        Quantity (with its unit in the text), the value printed in the thesis, the value computed here.

    Returns
    -------
    DataFrame
        Columns ``quantity``, ``thesis``, ``stallscope``, ``difference`` (stallscope - thesis).
    """
    df = pd.DataFrame(list(rows), columns=["quantity", "thesis", "stallscope"])
    df["difference"] = df["stallscope"] - df["thesis"]
    return df


# ---------------------------------------------------------------------------- stall-point records
def stall_point_record(
    sp: StallPoint, distortion: Distortion, *, seconds: float = float("nan"), radius: float = 1.5
) -> dict:
    """JSON-ready summary of a stall point: mean flow, neutral eigenvalue and the numbered modes.

    Parameters
    ----------
    sp : StallPoint
        From :func:`analysis.model.stall_point`.
    distortion : Distortion
        The distortion it was computed for (label, magnitude, extent, centre).
    seconds : float
        Wall-clock time of the search, s (NaN if not measured).
    radius : float
        Modes listed: ``|lambda| <= radius`` (rotor frequencies).

    Returns
    -------
    dict
        Keys ``label``, ``magnitude_dynamic_heads``, ``extent_deg`` (deg; 0 for uniform flow), ``center_deg``,
        ``mean_flow``, ``eigenvalue`` ``[re, im]`` (rotor frequencies), ``evaluations``, ``seconds`` and
        ``modes`` (list of ``{number, eigenvalue: [re, im], dominant_harmonic}``).
    """
    modes = [
        {
            "number": m.number,
            "eigenvalue": [m.eigenvalue.real, m.eigenvalue.imag],
            "dominant_harmonic": m.dominant_harmonic,
        }
        for m in sp.linear_model.modes(radius=radius)
    ]
    return {
        "label": distortion.label,
        "magnitude_dynamic_heads": 0.0 if distortion.is_uniform else distortion.magnitude,
        "extent_deg": 0.0 if distortion.is_uniform else distortion.extent_deg,
        "center_deg": distortion.center_deg,
        "mean_flow": sp.mean_flow,
        "eigenvalue": [sp.eigenvalue.real, sp.eigenvalue.imag],
        "evaluations": sp.evaluations,
        "seconds": seconds,
        "modes": modes,
    }


def read_stall_points(path) -> dict[str, dict]:
    """Read the stall-point file written by the ``model_stall_points`` rule: ``{name: record}``.

    Parameters
    ----------
    path : str or Path
        The JSON file (``stall_points.json`` under the model data folder).

    Returns
    -------
    dict of str to dict
        Distortion name -> the record of :func:`stall_point_record`, whose ``eigenvalue`` and the modes'
        eigenvalues come back as Python complex numbers.
    """
    import json
    from pathlib import Path

    data = json.loads(Path(path).read_text())
    points = data["stall_points"]
    for rec in points.values():
        rec["eigenvalue"] = complex(*rec["eigenvalue"])
        for m in rec["modes"]:
            m["eigenvalue"] = complex(*m["eigenvalue"])
    return points
