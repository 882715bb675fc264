"""Spatial Fourier-coefficient algebra (thesis §3.2, Appendix A, Appendix C.1).

Layout and conventions
----------------------
A real function of the annulus angle ``theta`` (radians, positive in the direction of rotor rotation)
with ``n`` harmonics is stored as the coefficient vector (thesis Eq. 3.2)::

    f = [f0, c1, s1, c2, s2, ..., cn, sn]          shape (2 n + 1,)

    f(theta) = f0 + sum_k c_k cos(k theta) + s_k sin(k theta)

Complex harmonics follow thesis Eq. 3.75: ``f_k = c_k + i s_k`` (``f_0`` real). With this
(non-standard) definition a wave ``f_k ~ exp(+i omega tau)`` travels WITH the rotor, and the
derivative ``d/dtheta`` acts as multiplication by ``-i k``. numpy's FFT returns the complex conjugate
of this; all conversions live here.

Products are computed pseudo-spectrally (FFT to a grid, multiply, FFT back) or, for the convolution
matrix ``F(g)`` of Eq. 3.3, from the exact Toeplitz structure of complex-coefficient convolution —
never with the brute-force double loop of App. A.
"""

from __future__ import annotations

import functools

import numpy as np

__all__ = [
    "n_harmonics",
    "n_coefficients",
    "harmonic_index",
    "truncate",
    "pad",
    "convolution_matrix",
    "convolution_matrices",
    "d_theta",
    "synthesize",
    "analyze",
    "analysis_matrix",
    "synthesis_matrix",
    "grid",
    "product",
    "to_complex_harmonics",
    "from_complex_harmonics",
    "harmonics_from_sensors",
    "complex_transfer_matrix",
    "real_to_complex_transform",
    "wave_phasor",
]


# ----------------------------------------------------------------------------- layout helpers
def n_coefficients(n: int) -> int:
    """Number of real coefficients ``2 n + 1`` of a series with ``n`` harmonics.

    Parameters
    ----------
    n : int
        Highest harmonic of the series.

    Returns
    -------
    int
        ``2 n + 1``.
    """
    return 2 * int(n) + 1


def n_harmonics(coeffs) -> int:
    """Number of harmonics ``n`` of a coefficient vector of length ``2 n + 1`` (last axis).

    Parameters
    ----------
    coeffs : array_like, shape (..., 2n+1)
        Real coefficients ``[f0, c1, s1, ..., cn, sn]``.

    Returns
    -------
    int
        ``n``.

    Raises
    ------
    ValueError
        If the last axis has even length.
    """
    m = np.shape(coeffs)[-1]
    if m % 2 != 1:
        raise ValueError(f"a Fourier coefficient vector has odd length 2n+1; got length {m}")
    return (m - 1) // 2


def harmonic_index(n: int) -> np.ndarray:
    """Harmonic number of each entry of the layout: ``[0, 1, 1, 2, 2, ..., n, n]``.

    Parameters
    ----------
    n : int
        Highest harmonic of the layout.

    Returns
    -------
    ndarray of int, shape (2n+1,)
    """
    return np.concatenate([[0], np.repeat(np.arange(1, n + 1), 2)])


def truncate(coeffs, n: int) -> np.ndarray:
    """Keep harmonics ``0..n`` of a coefficient vector (last axis); zero-padded if it has fewer.

    Parameters
    ----------
    coeffs : array_like, shape (..., 2m+1)
        Real coefficients.
    n : int
        Harmonics kept.

    Returns
    -------
    ndarray, shape (..., 2n+1)
    """
    coeffs = np.asarray(coeffs)
    if n > n_harmonics(coeffs):
        return pad(coeffs, n)
    return coeffs[..., : n_coefficients(n)]


def pad(coeffs, n: int) -> np.ndarray:
    """Zero-pad a coefficient vector (last axis) to ``n`` harmonics (truncated if it has more).

    Parameters
    ----------
    coeffs : array_like, shape (..., 2m+1)
        Real coefficients.
    n : int
        Harmonics of the result.

    Returns
    -------
    ndarray, shape (..., 2n+1), dtype of ``coeffs``
    """
    coeffs = np.asarray(coeffs)
    m = n_coefficients(n)
    if coeffs.shape[-1] >= m:
        return coeffs[..., :m]
    out = np.zeros(coeffs.shape[:-1] + (m,), dtype=coeffs.dtype)
    out[..., : coeffs.shape[-1]] = coeffs
    return out


# ----------------------------------------------------------------------------- complex harmonics
def to_complex_harmonics(coeffs) -> np.ndarray:
    """Complex harmonics ``[f0, c1 + i s1, ..., cn + i sn]`` (thesis Eq. 3.75) from a real layout.

    Parameters
    ----------
    coeffs : array_like, shape (..., 2n+1)

    Returns
    -------
    ndarray, complex, shape (..., n+1)
    """
    coeffs = np.asarray(coeffs)
    n = n_harmonics(coeffs)
    out = np.empty(coeffs.shape[:-1] + (n + 1,), dtype=complex)
    out[..., 0] = coeffs[..., 0]
    out[..., 1:] = coeffs[..., 1::2] + 1j * coeffs[..., 2::2]
    return out


def from_complex_harmonics(harmonics) -> np.ndarray:
    """Inverse of :func:`to_complex_harmonics` (the zeroth harmonic's imaginary part is dropped).

    Parameters
    ----------
    harmonics : array_like, complex, shape (..., n+1)
        ``[f0, c1 + i s1, ..., cn + i sn]`` (Eq. 3.75).

    Returns
    -------
    ndarray, float, shape (..., 2n+1)
        ``[f0, c1, s1, ..., cn, sn]``.
    """
    harmonics = np.asarray(harmonics)
    n = harmonics.shape[-1] - 1
    out = np.empty(harmonics.shape[:-1] + (2 * n + 1,), dtype=float)
    out[..., 0] = harmonics[..., 0].real
    out[..., 1::2] = harmonics[..., 1:].real
    out[..., 2::2] = harmonics[..., 1:].imag
    return out


def _to_two_sided(coeffs) -> np.ndarray:
    """Standard complex coefficients ``F_k`` for ``k = -n..n`` (f = sum F_k e^{i k theta})."""
    coeffs = np.asarray(coeffs, dtype=float)
    n = n_harmonics(coeffs)
    pos = 0.5 * (coeffs[..., 1::2] - 1j * coeffs[..., 2::2])  # k = 1..n
    out = np.empty(coeffs.shape[:-1] + (2 * n + 1,), dtype=complex)
    out[..., n] = coeffs[..., 0]
    out[..., n + 1 :] = pos
    out[..., :n] = np.conj(pos[..., ::-1])
    return out


# ----------------------------------------------------------------------------- matrices
def convolution_matrix(g, n_out: int | None = None, n_in: int | None = None) -> np.ndarray:
    """Fourier convolution matrix ``F(g)`` of thesis Eq. 3.3 / Appendix A.

    ``p = F(g) f`` gives the coefficients of ``p(theta) = g(theta) f(theta)``, exactly (no truncation
    inside the product); rows beyond ``n_out`` harmonics are dropped.

    Parameters
    ----------
    g : array_like, shape (2 n_g + 1,)
        Coefficients of the known factor.
    n_out : int, optional
        Harmonics kept in the product. Default ``n_g + n_in`` (the full product, as in App. A).
    n_in : int, optional
        Harmonics of the unknown factor ``f``. Default ``n_g``.

    Returns
    -------
    ndarray, shape (2 n_out + 1, 2 n_in + 1)
    """
    g = np.asarray(g, dtype=float)
    if g.ndim != 1:
        raise ValueError(f"g must be a 1-D coefficient vector; got shape {g.shape}")
    n_g = n_harmonics(g)
    n_in = n_g if n_in is None else int(n_in)
    n_out = n_g + n_in if n_out is None else int(n_out)
    return convolution_matrices(g[None], n_out, n_in)[0]


def convolution_matrices(g, n_out: int, n_in: int) -> np.ndarray:
    """The convolution matrices :func:`convolution_matrix` of a stack of coefficient vectors, formed together.

    Each matrix is the one :func:`convolution_matrix` gives for its row, bit for bit: the same Toeplitz gather and
    the same two complex matrix products per row (numpy's ``matmul`` multiplies a stack one matrix at a time), with
    the Python work paid once for the stack.

    Parameters
    ----------
    g : array_like, shape (k, 2 n_g + 1)
        Coefficients of ``k`` known factors (real layout of Eq. 3.2), one per row.
    n_out : int
        Harmonics kept in the products.
    n_in : int
        Harmonics of the unknown factor ``f``.

    Returns
    -------
    ndarray, shape (k, 2 n_out + 1, 2 n_in + 1)
        ``F(g_i)`` (thesis Eq. 3.3) for each row ``i``.
    """
    g = np.asarray(g, dtype=float)
    # Two-sided coefficients of g for |k| <= n_out + n_in (zero beyond n_g).
    G = _to_two_sided(pad(g, n_out + n_in))  # harmonics of g above n_out + n_in cannot couple
    T = G[:, _toeplitz_index(n_out, n_in)]  # Toeplitz: P_k = sum_j G_{k-j} F_j
    M = _real_from_two_sided(n_out) @ T @ _two_sided_from_real(n_in)
    return M.real.copy()


@functools.lru_cache(maxsize=64)
def _toeplitz_index(n_out: int, n_in: int) -> np.ndarray:
    """Index ``n_out + n_in + k - j`` into the two-sided coefficients of ``g`` (rows k = -n_out..n_out, columns
    j = -n_in..n_in): built once per shape (read-only)."""
    k_out = np.arange(-n_out, n_out + 1)
    k_in = np.arange(-n_in, n_in + 1)
    index = n_out + n_in + (k_out[:, None] - k_in[None, :])
    index.flags.writeable = False
    return index


def real_to_complex_transform(n: int) -> np.ndarray:
    """Matrix ``R`` with ``F = R f``: real layout -> two-sided standard coefficients k = -n..n.

    The standard coefficients are those of ``f = sum_k F_k exp(+i k theta)`` (numpy's sign, the conjugate of
    Eq. 3.75 for ``k > 0``): ``F_{+k} = (c_k - i s_k) / 2``, ``F_{-k} = (c_k + i s_k) / 2``.

    Parameters
    ----------
    n : int
        Highest harmonic, of both ``f`` and ``F``.

    Returns
    -------
    ndarray, complex, shape (2n+1, 2n+1)
        Rows ``k = -n..n``, columns the real layout ``[f0, c1, s1, ...]``.
    """
    return _two_sided_from_real(int(n)).copy()


@functools.lru_cache(maxsize=64)
def _two_sided_from_real(n: int) -> np.ndarray:
    """:func:`real_to_complex_transform`, built once per ``n`` (read-only: the convolution matrices share it)."""
    m = n_coefficients(n)
    R = np.zeros((m, m), dtype=complex)
    R[n, 0] = 1.0
    for k in range(1, n + 1):
        c, s = 2 * k - 1, 2 * k
        R[n + k, c], R[n + k, s] = 0.5, -0.5j
        R[n - k, c], R[n - k, s] = 0.5, 0.5j
    R.flags.writeable = False
    return R


@functools.lru_cache(maxsize=64)
def _real_from_two_sided(n: int) -> np.ndarray:
    """Inverse of :func:`real_to_complex_transform` (real layout from two-sided coefficients), built once per ``n``
    (read-only)."""
    m = n_coefficients(n)
    Q = np.zeros((m, m), dtype=complex)
    Q[0, n] = 1.0
    for k in range(1, n + 1):
        c, s = 2 * k - 1, 2 * k
        Q[c, n + k], Q[c, n - k] = 1.0, 1.0  # c_k = F_k + F_-k
        Q[s, n + k], Q[s, n - k] = 1j, -1j  # s_k = i (F_k - F_-k)
    Q.flags.writeable = False
    return Q


def d_theta(n: int) -> np.ndarray:
    """Derivative matrix ``D_theta`` (thesis Eq. 3.7): ``diag[0, [[0, 1], [-1, 0]], [[0, 2], [-2, 0]], ...]``.

    ``D f`` holds the coefficients of ``df/dtheta`` in the real layout: ``c_k -> k s_k``, ``s_k -> -k c_k``, i.e.
    multiplication by ``-i k`` of the complex harmonic ``c_k + i s_k`` (Eq. 3.75).

    Parameters
    ----------
    n : int
        Highest harmonic.

    Returns
    -------
    ndarray, shape (2n+1, 2n+1)
    """
    m = n_coefficients(n)
    D = np.zeros((m, m))
    k = np.arange(1, n + 1)
    D[2 * k - 1, 2 * k] = k
    D[2 * k, 2 * k - 1] = -k
    return D


# ----------------------------------------------------------------------------- grids and products
def grid(n_points: int) -> np.ndarray:
    """Equally spaced annulus angles ``2 pi j / n_points``, ``j = 0..n_points-1``.

    Parameters
    ----------
    n_points : int
        Number of grid points ``M``.

    Returns
    -------
    ndarray, shape (n_points,)
        Angles, rad, from 0 (inclusive) to ``2 pi`` (exclusive).
    """
    return 2.0 * np.pi * np.arange(n_points) / n_points


def synthesize(coeffs, theta) -> np.ndarray:
    """Evaluate ``f(theta)`` from coefficients (last axis) at arbitrary angles.

    Parameters
    ----------
    coeffs : array_like, shape (..., 2n+1)
        Real coefficients ``[f0, c1, s1, ...]``.
    theta : array_like
        Annulus angles, rad, positive with the rotor (any shape).

    Returns
    -------
    ndarray, shape ``coeffs.shape[:-1] + theta.shape``
        ``f(theta)``.
    """
    coeffs = np.asarray(coeffs, dtype=float)
    theta = np.asarray(theta, dtype=float)
    S = synthesis_matrix(n_harmonics(coeffs), theta)
    return (coeffs @ S.T).reshape(coeffs.shape[:-1] + theta.shape)


def synthesis_matrix(n: int, theta) -> np.ndarray:
    """Matrix ``S`` with ``f(theta_j) = (S f)_j``.

    Parameters
    ----------
    n : int
        Highest harmonic.
    theta : array_like
        Angles, rad (flattened to ``n_theta`` values).

    Returns
    -------
    ndarray, shape (n_theta, 2n+1)
        Columns ``1, cos(theta), sin(theta), cos(2 theta), ...``.
    """
    theta = np.asarray(theta, dtype=float).ravel()
    k = np.arange(1, n + 1)
    S = np.empty((theta.size, n_coefficients(n)))
    S[:, 0] = 1.0
    S[:, 1::2] = np.cos(np.outer(theta, k))
    S[:, 2::2] = np.sin(np.outer(theta, k))
    return S


def analysis_matrix(n: int, n_points: int) -> np.ndarray:
    """Matrix ``P`` with ``f = P f(theta_grid)`` on :func:`grid` (exact for band-limited data).

    Parameters
    ----------
    n : int
        Highest harmonic returned.
    n_points : int
        Points of the grid; ``n_points > 2 n`` required.

    Returns
    -------
    ndarray, shape (2n+1, n_points)

    Raises
    ------
    ValueError
        If ``n_points <= 2 n``.
    """
    if n_points <= 2 * n:
        raise ValueError(f"n_points must exceed 2*n = {2 * n} to resolve {n} harmonics; got {n_points}")
    return synthesis_matrix(n, grid(n_points)).T * np.where(harmonic_index(n) == 0, 1.0, 2.0)[:, None] / n_points


def analyze(values, n: int, axis: int = -1) -> np.ndarray:
    """Coefficients of harmonics ``0..n`` from samples on the equally spaced :func:`grid` (FFT).

    Parameters
    ----------
    values : array_like, real
        Samples along ``axis`` at ``theta_j = 2 pi j / M`` (``M`` samples).
    n : int
        Harmonics to return (``M > 2 n`` required).
    axis : int
        Axis of ``values`` that holds the ``M`` samples.

    Returns
    -------
    ndarray, shape with ``axis`` removed and a last axis of length 2n+1
        Real coefficients ``[f0, c1, s1, ..., cn, sn]``.
    """
    values = np.moveaxis(np.asarray(values, dtype=float), axis, -1)
    M = values.shape[-1]
    if M <= 2 * n:
        raise ValueError(f"need more than 2*n = {2 * n} samples to resolve {n} harmonics; got {M}")
    X = np.fft.rfft(values, axis=-1) / M
    out = np.empty(values.shape[:-1] + (n_coefficients(n),))
    out[..., 0] = X[..., 0].real
    out[..., 1::2] = 2.0 * X[..., 1 : n + 1].real
    out[..., 2::2] = -2.0 * X[..., 1 : n + 1].imag
    if M % 2 == 0 and n == M // 2:  # Nyquist bin is not doubled
        out[..., -2] *= 0.5
    return out


def product(f, g, n_out: int | None = None, oversample: int = 2) -> np.ndarray:
    """Coefficients of ``f(theta) g(theta)`` by FFT (pseudo-spectral, alias-free).

    Parameters
    ----------
    f, g : array_like, shape (2 n_f + 1,), (2 n_g + 1,)
        Real coefficients of the two factors.
    n_out : int, optional
        Harmonics kept (default ``n_f + n_g``, the exact full product).
    oversample : int
        Not used: the grid is always large enough for the full product (``> n_f + n_g + n_out`` points).

    Returns
    -------
    ndarray, shape (2 n_out + 1,)
        Real coefficients of ``f g``.
    """
    n_f, n_g = n_harmonics(f), n_harmonics(g)
    n_out = n_f + n_g if n_out is None else int(n_out)
    M = _fft_size(n_f + n_g + n_out + 1)
    th = grid(M)
    return analyze(synthesize(f, th) * synthesize(g, th), n_out)


def _fft_size(minimum: int) -> int:
    """Smallest even FFT-friendly size >= ``minimum``."""
    from scipy.fft import next_fast_len

    size = next_fast_len(int(minimum) + 1)
    return size + (size % 2)


# ----------------------------------------------------------------------------- sensors
def harmonics_from_sensors(values, sensor_angles_rad, n: int, axis: int = -1) -> np.ndarray:
    """Complex harmonics (Eq. 3.75 convention) from equally spaced discrete sensors.

    Parameters
    ----------
    values : array_like, shape (..., n_sensors) (sensor axis given by ``axis``)
        Sensor readings (any unit; the harmonics carry it).
    sensor_angles_rad : array_like, shape (n_sensors,)
        Sensor angles, radians, positive with the rotor; must be equally spaced (any offset).
    n : int
        Highest harmonic returned (``n < n_sensors / 2``).
    axis : int
        Axis of ``values`` along which the sensors lie.

    Returns
    -------
    ndarray, complex, shape (..., n + 1): ``[f0, c1 + i s1, ..., cn + i sn]``.
        ``c_k + i s_k = (2/K) sum_j v_j exp(+i k theta_j)`` (the conjugate of numpy's DFT).
    """
    values = np.moveaxis(np.asarray(values, dtype=float), axis, -1)
    theta = np.asarray(sensor_angles_rad, dtype=float)
    K = theta.size
    if values.shape[-1] != K:
        raise ValueError(f"values have {values.shape[-1]} sensors along axis {axis}; expected {K} (one per angle)")
    if 2 * n >= K:
        raise ValueError(f"{K} sensors resolve harmonics below {K / 2}; requested n = {n}")
    k = np.arange(n + 1)
    W = np.exp(1j * np.outer(theta, k)) * (2.0 / K)
    W[:, 0] = 1.0 / K
    return values @ W


# ----------------------------------------------------------------------------- transfer functions
def complex_transfer_matrix(G_real, harmonics_out, harmonics_in) -> np.ndarray:
    """Complex-harmonic transfer functions from real-coefficient ones (thesis Eqs. C.4–C.5).

    Parameters
    ----------
    G_real : array_like, complex, shape (2 n_y + 1, 2 n_u + 1, ...)
        Real-input real-output transfer functions between coefficient vectors, evaluated at
        ``s = i omega`` (any sign of omega), indexed ``[output, input, ...]``.
    harmonics_out, harmonics_in : sequence of int
        Harmonic numbers ``p`` (outputs) and ``q`` (inputs) wanted.

    Returns
    -------
    ndarray, complex, shape (len(harmonics_out), len(harmonics_in), ...)
        ``g_pq`` from complex input harmonic ``u_q = u_cq + i u_sq`` to complex output harmonic
        ``y_p = y_cp + i y_sp`` (for ``q = 0`` the real zeroth input, for ``p = 0`` the zeroth
        output): e.g. ``g_yu = ((g_cc + g_ss) - i (g_cs - g_sc)) / 2`` (Eq. C.4).
        Evaluated at negative omega this gives Eqs. C.6–C.8.
    """
    G_real = np.asarray(G_real)
    out = np.empty((len(harmonics_out), len(harmonics_in)) + G_real.shape[2:], dtype=complex)
    for a, p in enumerate(harmonics_out):
        for b, q in enumerate(harmonics_in):
            out[a, b] = _complex_entry(G_real, int(p), int(q))
    return out


def _complex_entry(G, p: int, q: int):
    if p == 0 and q == 0:
        return G[0, 0]
    if p == 0:
        return 0.5 * (G[0, 2 * q - 1] - 1j * G[0, 2 * q])
    cp, sp = 2 * p - 1, 2 * p
    if q == 0:
        return G[cp, 0] + 1j * G[sp, 0]
    cq, sq = 2 * q - 1, 2 * q
    return 0.5 * ((G[cp, cq] + G[sp, sq]) - 1j * (G[cp, sq] - G[sp, cq]))


# ----------------------------------------------------------------------------- travelling waves
def wave_phasor(n: int, q: int, direction: int = +1) -> np.ndarray:
    """Real-layout phasor of a unit travelling wave of harmonic ``q``: the ``e^{+i omega t}`` component.

    The wave's complex harmonic is ``u_q = e^{+i direction omega t}`` (Eq. 3.75: ``direction = +1`` a wave
    ``cos(q theta - omega t)``, co-rotating for ``omega > 0``; ``-1`` the opposite wave ``cos(q theta + omega t)``).
    Its real coefficients ``c_q = Re u_q``, ``s_q = Im u_q`` are ``P e^{i omega t} + conj(P) e^{-i omega t}`` with
    ``P`` the phasor returned here; :func:`synthesis_matrix` ``@ P`` gives the phasor at any angle,
    ``0.5 e^{-i direction q theta}`` (``q = 0``: the real cosine ``0.5``, either direction).

    Parameters
    ----------
    n : int
        Highest harmonic of the layout (``n >= q``).
    q : int
        Harmonic of the wave, ``0 <= q <= n``.
    direction : {+1, -1}
        Sign of the frequency of ``u_q``.

    Returns
    -------
    ndarray, complex, shape (2n+1,)
        ``[f0, c1, s1, ...]`` phasors: ``0.5`` at ``c_q`` (or ``f0``) and ``-0.5 i direction`` at ``s_q``, else 0.
    """
    if not 0 <= q <= n:
        raise ValueError(f"harmonic q = {q} outside 0..{n}")
    P = np.zeros(n_coefficients(n), dtype=complex)
    if q == 0:
        P[0] = 0.5
    else:
        P[2 * q - 1] = 0.5
        P[2 * q] = -0.5j * direction
    return P
