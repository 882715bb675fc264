"""Rig variants: a simulated compressor whose *true* parameters differ from the design values.

A real rig is never the compressor of its drawings: thesis App. E identifies, from uniform-flow transfer
functions, a rotor inertia 15 % below and a stator inertia twice the geometric value, a steeper
characteristic and less effective AGVs. To test parameter identification (:mod:`analysis.sysid.paramid`)
against a known answer, the simulator can run selected forced sets on such a "true" compressor
(``simulation.rig_variants.<name>`` in config/config.yaml, ``rig_variant`` column of the run sheet),
while every analysis stage keeps using the design compressor (``model.compressor``). The variant's
parameters are written to each run's ground truth and read only by tests and comparison tables.

A variant is a mapping of

* geometry overrides: any scalar field of :class:`analysis.model.Compressor` (``mu_r``, ``mu_s``,
  ``mu_a``, ``x_m``, ``reaction``, ``tau_f``, ...), replacing the design value;
* ``psi_offset`` and ``psi_slope_change`` with ``pivot_flow``: the total-to-static characteristic becomes
  ``psi(phi) + psi_offset + psi_slope_change (phi - pivot_flow)`` (so at ``pivot_flow`` the slope is
  ``dpsi/dphi + psi_slope_change``);
* ``dpsi_dgamma_scale``: ``dpsi/dgamma`` multiplied by this factor (actuator effectiveness).
"""

from __future__ import annotations

import dataclasses

from analysis.rigdata.formats import NOMINAL  # the run-sheet value of rig_variant for the design compressor

__all__ = ["NOMINAL", "variant_compressor", "rig_compressor", "SHAPE_KEYS"]

#: Keys of a variant that reshape the characteristics (all others are scalar Compressor fields).
SHAPE_KEYS = ("psi_offset", "psi_slope_change", "pivot_flow", "dpsi_dgamma_scale")


def variant_compressor(compressor, spec: dict | None, name: str = "variant"):
    """The "true" compressor of a rig variant.

    Parameters
    ----------
    compressor : analysis.model.Compressor
        Design compressor.
    spec : dict or None
        Variant definition (module docstring); ``None`` or empty returns ``compressor`` unchanged.
    name : str
        Variant name, used in error messages and as the new compressor's name suffix.

    Returns
    -------
    analysis.model.Compressor

    Raises
    ------
    ValueError
        Unknown key, non-numeric value, or a slope change without ``pivot_flow``.
    """
    if not spec:
        return compressor
    scalar = {
        f.name
        for f in dataclasses.fields(compressor)
        if isinstance(getattr(compressor, f.name), float)
        and f.name not in ("wheel_speed_m_s", "rotor_speed_rpm", "mean_radius_m")
    }
    spec = dict(spec)
    unknown = sorted(k for k in spec if k not in scalar and k not in SHAPE_KEYS)
    if unknown:
        raise ValueError(
            f"rig variant {name!r}: unknown key(s) {unknown}; expected Compressor fields "
            f"{sorted(scalar)} or {list(SHAPE_KEYS)}"
        )
    for k, v in spec.items():
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            raise ValueError(f"rig variant {name!r}: {k} must be a number, got {v!r}")
    offset = float(spec.pop("psi_offset", 0.0))
    slope = float(spec.pop("psi_slope_change", 0.0))
    gscale = float(spec.pop("dpsi_dgamma_scale", 1.0))
    if slope != 0.0 and "pivot_flow" not in spec:
        raise ValueError(
            f"rig variant {name!r}: psi_slope_change needs pivot_flow (the flow about which the slope turns)"
        )
    pivot = float(spec.pop("pivot_flow", 0.0))
    psi = list(compressor.psi_coeffs)
    if len(psi) < 2:
        raise ValueError(
            f"rig variant {name!r}: the characteristic needs a linear term (psi polynomial of degree >= 1)"
        )
    psi[-2] += slope
    psi[-1] += offset - slope * pivot
    changes = {k: float(v) for k, v in spec.items()}
    return compressor.replace(
        psi_coeffs=tuple(psi),
        dpsi_dgamma_coeffs=tuple(gscale * c for c in compressor.dpsi_dgamma_coeffs),
        name=f"{compressor.name} ({name})",
        **changes,
    )


def rig_compressor(compressor, variants: dict | None, name: str = NOMINAL):
    """The compressor of rig variant ``name`` of ``variants`` (``simulation.rig_variants``).

    ``name == "nominal"`` returns the design ``compressor`` itself.

    Parameters
    ----------
    compressor : analysis.model.Compressor
        The design compressor.
    variants : dict or None
        ``simulation.rig_variants``: variant name -> parameter changes (:func:`variant_compressor`).
    name : str
        The run's ``rig_variant``.

    Returns
    -------
    analysis.model.Compressor
        The compressor the run is simulated on.

    Raises
    ------
    ValueError
        ``name`` is not a key of ``variants`` (the message lists the known ones).
    """
    if name == NOMINAL:
        return compressor
    variants = variants or {}
    if name not in variants:
        raise ValueError(
            f"rig_variant {name!r} is not defined under simulation.rig_variants (known: {sorted(variants)})"
        )
    return variant_compressor(compressor, variants[name], name)
