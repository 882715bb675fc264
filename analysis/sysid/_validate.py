"""Validation of arrays at the public boundary of :mod:`analysis.sysid`.

Every check raises :class:`ValueError` whose message names the argument and says what was expected
and what was found ("expected X, got Y").
"""

from __future__ import annotations

import numpy as np


def frequency_vector(frequency, name: str = "frequency") -> np.ndarray:
    """Return ``frequency`` as a finite, strictly increasing 1-D float array (rotor frequencies)."""
    w = np.asarray(frequency)
    if w.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array of frequencies, got shape {w.shape}")
    if w.size < 2:
        raise ValueError(f"{name}: expected at least 2 frequencies, got {w.size}")
    if np.iscomplexobj(w):
        raise ValueError(f"{name}: expected real frequencies (rotor frequencies, s = i*omega), got complex values")
    w = w.astype(float)
    if not np.all(np.isfinite(w)):
        raise ValueError(f"{name}: expected finite values, got {int(np.sum(~np.isfinite(w)))} NaN/inf entries")
    dw = np.diff(w)
    if np.any(dw == 0):
        k = int(np.flatnonzero(dw == 0)[0])
        raise ValueError(f"{name}: expected distinct frequencies, got a duplicate {w[k]!r} at index {k + 1}")
    if np.any(dw < 0):
        k = int(np.flatnonzero(dw < 0)[0])
        raise ValueError(
            f"{name}: expected strictly increasing frequencies, got {w[k + 1]!r} after {w[k]!r} at index {k + 1}"
        )
    return w


def response_array(response, n_freq: int, name: str = "response") -> tuple[np.ndarray, bool]:
    """Return ``response`` as complex ``(n_out, n_in, n_freq)`` and whether the input was 1-D (SISO)."""
    g = np.asarray(response)
    siso = g.ndim == 1
    if siso:
        g = g[None, None, :]
    elif g.ndim == 2:
        g = g[:, None, :]
    if g.ndim != 3:
        raise ValueError(
            f"{name}: expected shape (n_freq,), (n_out, n_freq) or (n_out, n_in, n_freq), got {np.shape(response)}"
        )
    if g.shape[-1] != n_freq:
        raise ValueError(
            f"{name}: expected last axis of length n_freq = {n_freq} (frequency), got shape {np.shape(response)}"
        )
    if not np.issubdtype(g.dtype, np.number):
        raise ValueError(f"{name}: expected numeric values, got dtype {g.dtype}")
    g = g.astype(complex)
    if not np.all(np.isfinite(g)):
        raise ValueError(f"{name}: expected finite values, got {int(np.sum(~np.isfinite(g)))} NaN/inf entries")
    return g, siso


def positive_like(values, shape: tuple[int, ...], name: str) -> np.ndarray | None:
    """Broadcast positive finite per-point values (weights or STD) to ``shape``; ``None`` passes through."""
    if values is None:
        return None
    v = np.asarray(values)
    if np.iscomplexobj(v):
        raise ValueError(f"{name}: expected real positive values, got complex")
    v = v.astype(float)
    if v.ndim == 1 and len(shape) == 3 and v.shape[0] == shape[-1]:
        v = np.broadcast_to(v, shape)
    try:
        v = np.broadcast_to(v, shape)
    except ValueError:
        raise ValueError(f"{name}: expected shape {shape} (or broadcastable), got {np.shape(values)}") from None
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: expected finite values, got {int(np.sum(~np.isfinite(v)))} NaN/inf entries")
    if np.any(v <= 0):
        raise ValueError(f"{name}: expected strictly positive values, got minimum {float(v.min())!r}")
    return np.array(v)


def positive_int(value, name: str, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value}")
    return int(value)


def choice(value, name: str, allowed) -> str:
    if value not in allowed:
        raise ValueError(
            f"Invalid value for the '{name}' parameter. Allowed values are {sorted(allowed)}, but got {value!r} instead."
        )
    return value
