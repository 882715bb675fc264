"""Validation of arrays at the public boundary of :mod:`analysis.sysid`.

Every check raises :class:`ValueError` whose message names the argument and says what was expected
and what was found ("expected X, got Y").
"""

from __future__ import annotations

import numpy as np


def frequency_vector(frequency, name: str = "frequency") -> np.ndarray:
    """Return ``frequency`` as a finite, strictly increasing 1-D float array (rotor frequencies).

    Parameters
    ----------
    frequency : array_like, shape (n_freq,)
        Frequencies ``omega`` in rotor frequencies (``s = i omega``); real, at least 2, may be negative.
    name : str
        Argument name for the messages.

    Returns
    -------
    ndarray, shape (n_freq,), float
        The frequencies, rotor frequencies.

    Raises
    ------
    ValueError
        Not 1-D, fewer than 2 values, complex, not finite, or not strictly increasing.
    """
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
    """Return ``response`` as complex ``(n_out, n_in, n_freq)`` and whether the input was 1-D (SISO).

    Parameters
    ----------
    response : array_like, shape (n_freq,), (n_out, n_freq) or (n_out, n_in, n_freq)
        Frequency response ``g(i omega)`` (dimensionless transfer-function values); a 2-D array is one input.
    n_freq : int
        Number of frequencies (the length of the last axis).
    name : str
        Argument name for the messages.

    Returns
    -------
    g : ndarray, shape (n_out, n_in, n_freq), complex
        The response.
    siso : bool
        ``response`` was 1-D (one output, one input).

    Raises
    ------
    ValueError
        Another number of axes, a last axis not of length ``n_freq``, non-numeric or non-finite values.
    """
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
    """Broadcast positive finite per-point values (weights or STD) to ``shape``; ``None`` passes through.

    Parameters
    ----------
    values : array_like or None
        Weights (dimensionless) or standard deviations (units of the response), broadcastable to ``shape``;
        a 1-D array of length ``shape[-1]`` is one value per frequency.
    shape : tuple of int
        Target shape, ``(n_out, n_in, n_freq)``.
    name : str
        Argument name for the messages.

    Returns
    -------
    ndarray of shape ``shape``, float, or None
        A copy of the broadcast values; None if ``values`` is None.

    Raises
    ------
    ValueError
        Complex, not broadcastable, not finite or not strictly positive values.
    """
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
    """Check that ``value`` is an integer (not a bool) of at least ``minimum``.

    Parameters
    ----------
    value : int or numpy integer
        The value to check (an order, a count).
    name : str
        Argument name for the messages.
    minimum : int
        Smallest value allowed.

    Returns
    -------
    int
        ``value`` as a Python int.

    Raises
    ------
    ValueError
        Not an integer, or below ``minimum``.
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value}")
    return int(value)


def choice(value, name: str, allowed) -> str:
    """Check that ``value`` is one of ``allowed``.

    Parameters
    ----------
    value : str
        The option given.
    name : str
        Parameter name for the message.
    allowed : collection of str
        The values allowed.

    Returns
    -------
    str
        ``value`` unchanged.

    Raises
    ------
    ValueError
        ``value`` not in ``allowed`` (the message lists them).
    """
    if value not in allowed:
        raise ValueError(
            f"Invalid value for the '{name}' parameter. Allowed values are {sorted(allowed)}, but got {value!r} instead."
        )
    return value
