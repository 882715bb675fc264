"""Report products of the rig description (thesis Chapter 2): Figs. 2.3, 2.4 and Tables 2.1, 2.2.

Data and drawing are split: ``*_data`` functions return plain arrays/DataFrames, ``fig_*`` draw them on a new
:class:`matplotlib.figure.Figure` (:mod:`analysis.report.plots`, no pyplot) which they return.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from analysis.report.plots import degrees_axis, figure, finished, new_figure
from analysis.rigdata.description import RigConfig

__all__ = ["distortion_profiles", "fig_2_3", "fig_2_4", "table_2_1", "table_2_2"]


def distortion_profiles(distortions: dict, labels=("d08", "d19"), n: int = 721):
    """Inlet total-pressure deficit ``-dp_t / (1/2 rho c_x^2)`` around the annulus (Eq. 2.1) per screen.

    Parameters
    ----------
    distortions : dict
        ``model.distortions`` of the config: label -> ``magnitude`` (inlet dynamic heads), ``extent_deg``,
        ``center_deg`` (deg).
    labels : sequence of str
        The screens to draw (keys of ``distortions``).
    n : int
        Angles from 0 to 360° inclusive.

    Returns
    -------
    theta_deg : ndarray, shape (n,)
        Angle around the annulus, degrees, positive with the rotor.
    profiles : dict
        Label -> ndarray (n,), the deficit in inlet dynamic heads.
    """
    from analysis.model import Distortion

    th = np.linspace(0.0, 360.0, n)
    out = {}
    for lab in labels:
        d = distortions[lab]
        dist = Distortion.square(d["magnitude"], d["extent_deg"], d["center_deg"])
        # total_pressure is in rho u_w^2 with one dynamic head = phi^2/2: reference phi = 1 gives dynamic heads x 1/2
        out[lab] = -dist.total_pressure(np.deg2rad(th), reference_flow=1.0) / 0.5
    return th, out


def fig_2_3(distortions: dict, labels=("d08", "d19")):
    """Fig. 2.3: distortion magnitude (inlet dynamic heads, Eq. 2.1) and extent of the square screens.

    Parameters
    ----------
    distortions : dict
        ``model.distortions`` of the validated config: label -> ``magnitude``, ``extent_deg``, ``center_deg``,
        ``label`` (the legend text).
    labels : sequence of str
        The screens drawn, in legend order.

    Returns
    -------
    matplotlib.figure.Figure
    """
    th, prof = distortion_profiles(distortions, labels)
    fig, ax = new_figure(figsize=(6.4, 3.6))
    styles = ["-", "--", ":"]
    for k, lab in enumerate(labels):
        d = distortions[lab]
        ax.plot(th, prof[lab], styles[k % 3], color="k", label=d["label"])
        c, e = d["center_deg"], d["extent_deg"]
        y = -0.08 - 0.17 * k
        ax.annotate("", xy=(c - e / 2, y), xytext=(c + e / 2, y), arrowprops=dict(arrowstyle="<->", lw=0.8))
        ax.text(c, y - 0.015, f"extent {e:.0f}° ({lab})", ha="center", va="bottom", fontsize=7)
        ax.annotate(
            "",
            xy=(c + e / 2 + 12 + 14 * k, 0),
            xytext=(c + e / 2 + 12 + 14 * k, d["magnitude"]),
            arrowprops=dict(arrowstyle="<->", lw=0.8),
        )
        ax.text(c + e / 2 + 15 + 14 * k, d["magnitude"] / 2, f"{d['magnitude']:g}", fontsize=8, va="center")
    degrees_axis(ax, r"$\theta$ (deg, positive with the rotor)")
    ax.set_ylim(-0.5, 2.3)
    ax.invert_yaxis()
    ax.set_ylabel(r"$-\Delta p_t / \frac{1}{2}\rho \bar c_x^2$  (inlet dynamic heads)")
    ax.set_title("Distortion magnitude and extent (square screens)")
    ax.legend(loc="lower left", fontsize=8, frameon=False)
    ax.grid(alpha=0.3)
    return finished(fig)  # ticks frozen, title placed, passes memoised: the same pixels, saved for less


def sensor_layout(rig: RigConfig) -> dict:
    """Angles of every instrument of Fig. 2.4 from the rig description.

    Parameters
    ----------
    rig : RigConfig
        The rig description (``config/rigs/*.yaml``).

    Returns
    -------
    dict
        Instrument group (legend text with its count) -> ndarray of angles, degrees, positive with the rotor.
    """
    return {
        "hot-wires (16)": rig.hotwire_angles_deg,
        "total-static Pitot probes (8)": rig.pitot_angles_deg,
        "upstream static taps (8)": rig.upstream_tap_angles_deg,
        "downstream static taps (8)": rig.downstream_tap_angles_deg,
        "AGVs (12)": rig.vane_angles_deg,
        "screen Pitot probes (2)": np.asarray(rig["screen_pitot_probes"]["angles_deg"], float),
    }


def fig_2_4(rig: RigConfig, distortion: dict | None = None):
    """Fig. 2.4: sensor locations around the annulus (left) and along the axis (right).

    Parameters
    ----------
    rig : RigConfig
        The rig description: instrument angles (:func:`sensor_layout`) and the measurement station ``x_m``.
    distortion : dict, optional
        A ``model.distortions`` entry (``magnitude``, ``center_deg``, ``extent_deg``, deg) whose screen is shaded
        when its magnitude is positive; None: no screen.

    Returns
    -------
    matplotlib.figure.Figure
    """
    lay = sensor_layout(rig)
    fig = figure((10, 4.6))
    ax = fig.add_subplot(1, 2, 1, projection="polar")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)  # theta positive with the rotor (clockwise looking downstream)
    spec = {
        "hot-wires (16)": (1.0, "o", "k"),
        "total-static Pitot probes (8)": (1.0, "^", "tab:red"),
        "upstream static taps (8)": (1.12, "s", "tab:blue"),
        "downstream static taps (8)": (1.24, "s", "tab:cyan"),
        "AGVs (12)": (0.82, "|", "tab:green"),
        "screen Pitot probes (2)": (0.62, "D", "tab:purple"),
    }
    for name, ang in lay.items():
        r, mk, col = spec[name]
        rr = r + (0.05 if "Pitot probes (8)" in name else 0.0)
        ax.plot(
            np.deg2rad(ang),
            np.full(ang.size, rr),
            mk,
            color=col,
            ms=7 if mk != "|" else 14,
            mew=2 if mk == "|" else 1,
            ls="none",
            label=name,
        )
    if distortion is not None and distortion["magnitude"] > 0:
        c, e = distortion["center_deg"], distortion["extent_deg"]
        t = np.deg2rad(np.linspace(c - e / 2, c + e / 2, 60))
        ax.fill_between(t, 0.45, 0.55, color="0.6", alpha=0.6, label=f"screen ({e:.0f}° extent)")
    for k, a in enumerate(lay["hot-wires (16)"]):
        ax.text(np.deg2rad(a), 0.9, f"{k + 1}", fontsize=6, ha="center", va="center")
    ax.set_rmax(1.35)
    ax.set_rticks([])
    ax.set_thetagrids(np.arange(0, 360, 45))
    ax.set_xlabel("around the annulus (deg, positive with the rotor)", fontsize=8)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7, frameon=False)
    # axial stations (mean radii from the compressor face, x < 0 upstream)
    ax2 = fig.add_axes([0.64, 0.14, 0.34, 0.3])
    x_m = rig.axial_station
    stations = [
        (-2.5, "screen", 0.85),
        (x_m, f"hot-wires, Pitot,\nstatic taps (x_m = {x_m:g})", 0.6),
        (-0.15, "IGV + AGVs", 0.35),
        (0.0, "compressor face", 0.1),
    ]
    for x, lab, yy in stations:
        ax2.axvline(x, color="k", lw=0.8)
        ax2.text(x - 0.04, yy, lab, fontsize=7, ha="right", va="center", transform=ax2.get_xaxis_transform())
    ax2.axvspan(0.0, 0.9, color="0.85")
    ax2.text(0.45, 0.5, "3 stages", ha="center", va="center", fontsize=7, transform=ax2.get_xaxis_transform())
    ax2.set_title("along the axis", fontsize=8)
    ax2.set_xlim(-2.8, 1.0)
    ax2.set_yticks([])
    ax2.set_xlabel("axial position x (mean radii)", fontsize=8)
    ax2.tick_params(labelsize=7)
    fig.suptitle("Sensor locations (rig description config/rigs, thesis §2.3)", fontsize=10, y=1.03)
    return finished(fig)


def table_2_1(rig: RigConfig) -> pd.DataFrame:
    """Table 2.1: design parameters (from the rig configuration).

    Parameters
    ----------
    rig : RigConfig
        Reads ``tables.table_2_1.rows``.

    Returns
    -------
    pandas.DataFrame
        Columns ``Parameter``, ``Value``.
    """
    rows = rig["tables"]["table_2_1"]["rows"]
    return pd.DataFrame(rows, columns=["Parameter", "Value"])


def table_2_2(rig: RigConfig) -> pd.DataFrame:
    """Table 2.2: blade-row parameters (from the rig configuration).

    Parameters
    ----------
    rig : RigConfig
        Reads ``tables.table_2_2``: ``columns`` and ``rows``.

    Returns
    -------
    pandas.DataFrame
        One row per blade row, the configured columns.
    """
    t = rig["tables"]["table_2_2"]
    return pd.DataFrame(t["rows"], columns=t["columns"])
