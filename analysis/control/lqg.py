"""LQG controller as the thesis designed it (§5.2.1), for evaluation on the XHG closed loop.

Steps (:func:`design_lqg`):

1. **Design model.** The *basic* Hynes–Greitzer model with the slope of ``psi`` left of its peak reduced by a
   factor (:class:`ReducedSlopeCompressor`) until its predicted stall point equals the configured target (the
   thesis: the measured one), at ``phi_design = target (1 + design_offset)`` (Fig. 5.1: ``phi_stall - 1 %``).
   Inputs: the commanded AGV harmonics 0..H through the servos (the actuator dynamics are in the design model,
   as in the thesis) and the vane layout; outputs: the measured harmonics 0..H (sensor DFT of the layout). The
   loop delay (hold + computation, ``(d + 1/2) T``) enters as a first-order Padé term (our choice: the thesis
   does not say how its design handled the delay).
2. **Modal reduction** (:func:`modal_reduce`): keep the plant modes inside the ``radius`` circle (3 omega_r;
   Fig. 5.1), residualize the others (their DC gain goes into the feedthrough: the thesis's "approximated by
   constants at low frequencies"). :func:`gpq_match` measures how well the reduced ``g_pq`` match the full
   model's up to 2 omega_r.
3. **LQR** (``control.lqr``) with ``Q = q_y C^T C + q_x I``, ``R = r I`` (config), and a steady-state
   **Kalman filter** (``control.lqe``) with process noise of intensity ``I`` on every state and measurement
   noise ``c I``; ``c`` is bisected so that the filter bandwidth (:func:`kalman_bandwidth`) is the configured
   value (thesis: 1–2 omega_r).
4. **Controller reduction** to at most ``controller_states`` states by the same modal truncation with
   residualization (the thesis: "the modes of the LQG controller again separated into slow and fast modes").
5. **Discretization** at the DAQ period (Tustin) for the exact sampled-data loop of :mod:`analysis.control.loop`.

What is ours: the modal truncation (real Schur form reordered by ``scipy.linalg.schur`` and decoupled with a
Sylvester equation) because python-control's ``balred``/``modred`` need slycot (absent) and the thesis reduces
by modes, not by Hankel singular values; the bandwidth definition; the bisection on ``c``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.optimize

from analysis import fourier
from analysis.control.loop import DiscreteController, LoopStructure, pade_state_space
from analysis.model.compressor import Compressor
from analysis.model.distortion import Distortion
from analysis.model.linear import LinearModel
from analysis.model.sweeps import ModelSettings

__all__ = [
    "ReducedSlopeCompressor",
    "LQGSettings",
    "LQGDesign",
    "design_lqg",
    "modal_reduce",
    "gpq_match",
    "kalman_bandwidth",
    "tune_slope",
    "design_plant",
    "care_gain",
    "tustin",
    "rig_lqg_settings",
    "design_rig_lqg",
]


@dataclass(frozen=True)
class ReducedSlopeCompressor(Compressor):
    """A compressor whose total-to-static characteristic left of its peak is flattened by ``slope_factor``:
    ``psi(phi) = psi_pk + f (psi_0(phi) - psi_pk)`` for ``phi < phi_peak`` (value and slope continuous)."""

    slope_factor: float = 1.0
    phi_peak: float = 0.5

    @classmethod
    def of(cls, comp: Compressor, slope_factor: float, search=(0.3, 0.7)) -> "ReducedSlopeCompressor":
        """``comp`` with its characteristic left of the peak flattened by ``slope_factor``.

        Parameters
        ----------
        comp : Compressor
            The compressor (its polynomial ``psi_coeffs``).
        slope_factor : float
            f: the slope of psi left of its peak times f (dimensionless; 1 = unchanged).
        search : tuple of float
            Flow-coefficient bracket (low, high) in which the peak of psi is found.

        Returns
        -------
        ReducedSlopeCompressor
            Every field of ``comp``, the factor and the flow coefficient phi_peak of the peak.
        """
        res = scipy.optimize.minimize_scalar(
            lambda p: -np.polyval(comp.psi_coeffs, p), bounds=search, method="bounded", options={"xatol": 1e-10}
        )
        base = {f.name: getattr(comp, f.name) for f in dataclasses.fields(Compressor)}
        return cls(**base, slope_factor=float(slope_factor), phi_peak=float(res.x))

    def psi(self, phi):
        """Total-to-static pressure rise psi (dimensionless), flattened left of the peak.

        Parameters
        ----------
        phi : float or ndarray
            Flow coefficient.

        Returns
        -------
        ndarray
            psi at ``phi`` (same shape).
        """
        p = np.polyval(self.psi_coeffs, phi)
        pk = np.polyval(self.psi_coeffs, self.phi_peak)
        return np.where(np.asarray(phi) < self.phi_peak, pk + self.slope_factor * (p - pk), p)

    def dpsi_dphi(self, phi):
        """Slope d psi / d phi (dimensionless) of the flattened characteristic at the flow coefficient ``phi``
        (float or ndarray): ``slope_factor`` times the original slope left of the peak.

        Parameters
        ----------
        phi : float or ndarray
            As :meth:`psi`.

        Returns
        -------
        ndarray, the shape of ``phi``
        """
        d = np.polyval(np.polyder(self.psi_coeffs), phi)
        return np.where(np.asarray(phi) < self.phi_peak, self.slope_factor * d, d)


@dataclass(frozen=True)
class LQGSettings:
    """``control.lqg`` config: see the module docstring."""

    targets: dict  # {distortion: target open-loop stall point of the design model}
    design_offset_pct: float = -1.0
    radius: float = 3.0
    match_to: float = 2.0
    output_weight: float = 1.0
    state_weight: float = 1e-3
    input_weight: float = 1.0
    kalman_bandwidth: float = 1.5
    controller_states: int = 10
    pade_order: int = 1
    slope_bounds: tuple = (0.05, 1.0)

    @classmethod
    def from_config(cls, cfg: dict) -> "LQGSettings":
        """Settings from the rig file's ``control.lqg`` mapping.

        Parameters
        ----------
        cfg : dict
            ``targets`` (required: {distortion: stall point of the design model}) and any other field of
            :class:`LQGSettings`; a field left out keeps the class's value.

        Returns
        -------
        LQGSettings
            ``slope_bounds`` as a tuple.

        Raises
        ------
        ValueError
            An unknown field, or no ``targets``.
        """
        known = {f.name for f in dataclasses.fields(cls)}
        bad = sorted(set(cfg) - known)
        if bad:
            raise ValueError(f"control.lqg: unknown field(s) {bad}; expected some of {sorted(known)}")
        if "targets" not in cfg:
            raise ValueError("control.lqg.targets: missing (the design model's stall point per distortion)")
        vals = dict(cfg)
        vals["slope_bounds"] = tuple(vals.get("slope_bounds", cls.slope_bounds))
        return cls(**vals)


@dataclass
class LQGDesign:
    """Result of :func:`design_lqg` (numbers for the report in :meth:`summary`)."""

    controller: DiscreteController
    continuous: tuple  # (Ac, Bc, Cc, Dc) reduced controller, continuous
    design_closed_loop: np.ndarray  # eigenvalues of the design model with the full LQG
    slope_factor: float
    design_stall: float
    design_flow: float
    n_plant_modes: int
    reduced_plant_states: int
    full_controller_states: int
    noise_ratio: float
    bandwidth: float
    gpq_error: float
    reduced_controller_closed_loop: np.ndarray

    def summary(self) -> dict:
        """The design's numbers for the report (JSON-ready).

        Returns
        -------
        dict
            ``slope_factor``, ``design_stall`` and ``design_flow`` (flow coefficients), the state counts, the
            noise ratio c, the Kalman bandwidth (rotor frequencies), the g_pq match error and the largest growth
            rates of the design loop with the full and the reduced controller (rotor frequencies).
        """
        return {
            "slope_factor": self.slope_factor,
            "design_stall": self.design_stall,
            "design_flow": self.design_flow,
            "plant_modes_inside_radius": self.n_plant_modes,
            "reduced_plant_states": self.reduced_plant_states,
            "full_controller_states": self.full_controller_states,
            "controller_states": self.controller.n_states,
            "measurement_noise_ratio_c": self.noise_ratio,
            "kalman_bandwidth_omega_r": self.bandwidth,
            "gpq_max_relative_error_to_match": self.gpq_error,
            "design_loop_max_growth": float(self.design_closed_loop.real.max()),
            "design_loop_reduced_controller_max_growth": float(self.reduced_controller_closed_loop.real.max()),
        }


# ---------------------------------------------------------------------------- modal reduction
def modal_reduce(A, B, C, D, keep, *, residualize: bool = True):
    """Modal truncation: keep the eigenvalues selected by ``keep(lambda) -> bool``; the rest are residualized.

    Real Schur form with the kept eigenvalues first, decoupled by a Sylvester equation
    (``T11 X - X T22 = -T12``), so the kept part is exactly the modal subsystem.

    Parameters
    ----------
    A, B, C, D : array_like
        Continuous state space, shapes (n, n), (n, m), (p, n), (p, m).
    keep : callable
        ``keep(lambda) -> bool`` for a (complex) eigenvalue of ``A``.
    residualize : bool
        Add the DC gain of the dropped modes to the feedthrough (else ``D`` unchanged).

    Returns
    -------
    (Ar, Br, Cr, Dr), n_kept
        The reduced system, shapes (k, k), (k, m), (p, k), (p, m), and k.

    Raises
    ------
    ValueError
        No eigenvalue kept.
    """
    A, B, C, D = (np.asarray(M, float) for M in (A, B, C, D))

    def sel(re, im):
        return bool(keep(complex(re, im)))

    T, Z, k = scipy.linalg.schur(A, output="real", sort=sel)
    if k == 0:
        raise ValueError("modal_reduce: no eigenvalue selected")
    Bt, Ct = Z.T @ B, C @ Z
    if k == A.shape[0]:
        return (T, Bt, Ct, D.copy()), k
    T11, T12, T22 = T[:k, :k], T[:k, k:], T[k:, k:]
    X = scipy.linalg.solve_sylvester(T11, -T22, -T12)
    B1, B2 = Bt[:k] - X @ Bt[k:], Bt[k:]
    C1, C2 = Ct[:, :k], Ct[:, :k] @ X + Ct[:, k:]
    Dr = D - C2 @ np.linalg.solve(T22, B2) if residualize else D.copy()
    return (T11, B1, C1, Dr), k


def _freq(A, B, C, D, w):
    n = A.shape[0]
    return np.stack([C @ np.linalg.solve(1j * wi * np.eye(n) - A, B) + D for wi in w], axis=-1)


def gpq_match(full, reduced, H: int, w_max: float = 2.0, n: int = 80) -> float:
    """Largest error of the reduced complex ``g_pq`` (p, q = 0..H, both signs of omega, |omega| <= w_max)
    relative to the largest |g_pq| of the full model.

    Parameters
    ----------
    full, reduced : tuple of ndarray
        ``(A, B, C, D)`` on real harmonic coefficients (inputs and outputs 2H+1).
    H : int
        Highest harmonic compared.
    w_max : float
        Highest frequency |omega| (rotor frequencies).
    n : int
        Frequencies per sign of omega.

    Returns
    -------
    float
        ``max |g_full - g_reduced| / max |g_full|`` (dimensionless).
    """
    w = np.concatenate([-np.linspace(w_max, 0.01, n), np.linspace(0.01, w_max, n)])
    h = list(range(H + 1))
    Gf = fourier.complex_transfer_matrix(_freq(*full, w), h, h)
    Gr = fourier.complex_transfer_matrix(_freq(*reduced, w), h, h)
    return float(np.abs(Gf - Gr).max() / np.abs(Gf).max())


def kalman_bandwidth(A, C, L, w=None) -> float:
    """Bandwidth of the Kalman filter: the highest frequency at which the largest singular value of its
    measurement-to-estimate map ``C (i w I - A + L C)^-1 L`` is at least ``1/sqrt(2)`` (rotor frequencies).

    Parameters
    ----------
    A : ndarray, shape (n, n)
        State matrix of the design model.
    C : ndarray, shape (p, n)
        Its measurement matrix.
    L : ndarray, shape (n, p)
        Kalman gain.
    w : array_like or None
        Frequencies searched (rotor frequencies); None = 240 from 0.01 to 6.

    Returns
    -------
    float
        The bandwidth (rotor frequencies); 0 if the map is below ``1/sqrt(2)`` at every frequency.
    """
    w = _BANDWIDTH_GRID if w is None else np.asarray(w)
    above = np.flatnonzero(_filter_gain(A - L @ C, C, L, w) >= 1 / np.sqrt(2))
    return float(w[above[-1]]) if above.size else 0.0


_BANDWIDTH_GRID = np.linspace(0.01, 6.0, 240)  # kalman_bandwidth's frequencies (rotor frequencies)


def _filter_gain(Af, C, L, w) -> np.ndarray:
    """Largest singular value of ``C (i w I - Af)^-1 L`` at each frequency of ``w`` (stacked: one solve and one SVD
    call for all, the same LAPACK calls per frequency as one at a time)."""
    resolvent = 1j * np.asarray(w)[:, None, None] * np.eye(Af.shape[0]) - Af
    return np.linalg.svd(C @ np.linalg.solve(resolvent, L), compute_uv=False)[:, 0]


def _modal_filter_gain(Af, C, L, w) -> np.ndarray:
    """:func:`_filter_gain` from the eigendecomposition ``Af = V diag(lam) V^-1``, decomposed once:
    ``C V diag(1 / (i w - lam)) V^-1 L`` (one small product per frequency instead of an LU solve; the same gains
    to round-off times the condition of ``V``); NaN where ``Af`` has no complete set of eigenvectors."""
    lam, V = np.linalg.eig(Af)
    if not np.all(np.isfinite(lam)) or np.linalg.cond(V) > 1e8:
        return np.full(np.size(w), np.nan)
    CV, VL = C @ V, np.linalg.solve(V, L)
    resolvent = 1.0 / (1j * np.asarray(w)[:, None] - lam[None, :])  # (n_w, n)
    return np.linalg.svd((CV[None] * resolvent[:, None, :]) @ VL, compute_uv=False)[:, 0]


def _bandwidth_exceeds(A, C, L, target: float, chunk: int = 24) -> bool:
    """``kalman_bandwidth(A, C, L) > target`` (target >= 0) from the grid's frequencies above ``target`` only.

    The gains come from :func:`_modal_filter_gain`; every frequency whose modal gain is within 1e-6 (relative) of
    ``1/sqrt(2)`` (or not finite) is decided by :func:`_filter_gain`'s LU solves instead, so the answer is the
    plain computation's (``_filter_gain`` on every frequency) wherever the modal gains are right to 1e-6:
    the Kalman-bandwidth bisection makes the same decisions."""
    Af = A - L @ C
    w = _BANDWIDTH_GRID[_BANDWIDTH_GRID > target]
    threshold = 1 / np.sqrt(2)
    gain = _modal_filter_gain(Af, C, L, w)
    unsure = ~(np.abs(gain - threshold) > 1e-6 * threshold)  # NaN: unsure
    if np.any(gain[~unsure] >= threshold):
        return True
    idx = np.flatnonzero(unsure)
    return any(np.any(_filter_gain(Af, C, L, w[idx[i : i + chunk]]) >= threshold) for i in range(0, idx.size, chunk))


# ---------------------------------------------------------------------------- design model
def tune_slope(
    settings: ModelSettings, compressor: Compressor, distortion: Distortion, target: float, bounds=(0.05, 1.0)
) -> tuple[float, float]:
    """Slope factor left of the peak for which the basic model's stall point is ``target``.

    Parameters
    ----------
    settings : ModelSettings
        Harmonics and search of the model (its ``model`` is replaced by ``basic``).
    compressor : Compressor
        The compressor whose characteristic is flattened (:class:`ReducedSlopeCompressor`).
    distortion : Distortion
        The inlet distortion.
    target : float
        The design model's stall point (flow coefficient; ``control.lqg.targets``).
    bounds : tuple of float
        Bracket of slope factors (dimensionless).

    Returns
    -------
    (factor, stall point)
        The slope factor (Brent, to 1e-4) and the basic model's stall point (flow coefficient) with it.

    Raises
    ------
    ValueError
        ``target`` is outside the stall points of the bracket's ends.
    """
    basic = dataclasses.replace(settings, model="basic")
    searched: dict[float, float] = {}  # Brent's root is its last point: not searched twice

    def stall(f):
        if f not in searched:
            searched[f] = basic.stall_point(ReducedSlopeCompressor.of(compressor, f), distortion).mean_flow
        return searched[f]

    lo, hi = bounds
    s_lo, s_hi = stall(lo), stall(hi)
    if not (min(s_lo, s_hi) <= target <= max(s_lo, s_hi)):
        raise ValueError(
            f"control.lqg.targets: stall point {target} is outside what slope factors {bounds} give "
            f"({s_lo:.4f} .. {s_hi:.4f}) with the basic model"
        )
    f = scipy.optimize.brentq(lambda x: stall(x) - target, lo, hi, xtol=1e-4)
    return float(f), float(stall(f))


def care_gain(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> np.ndarray:
    """The LQR gain ``K = R^-1 B^T X`` of the continuous algebraic Riccati equation's stabilizing solution ``X``
    (:func:`scipy.linalg.solve_continuous_are`): ``control.lqr(A, B, Q, R)[0]`` as python-control computes it without
    slycot, and ``control.lqe``'s gain transposed for ``(A^T, C^T)``; without importing python-control (~2.5 s).

    Parameters
    ----------
    A : ndarray, shape (n, n)
        System matrix.
    B : ndarray, shape (n, m)
        Input matrix.
    Q : ndarray, shape (n, n)
        State weight (symmetric, positive semi-definite).
    R : ndarray, shape (m, m)
        Input weight (symmetric, positive definite).

    Returns
    -------
    ndarray, shape (m, n)
        The gain (``u = -K x``).
    """
    A, B, Q, R = (np.array(M, ndmin=2, dtype=float) for M in (A, B, Q, R))
    X = scipy.linalg.solve_continuous_are(A, B, Q, R)
    return np.linalg.solve(R, B.T @ X)


def tustin(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, T: float) -> tuple[np.ndarray, ...]:
    """The bilinear (Tustin) discretization at sample period ``T``: ``scipy.signal.cont2discrete((A, B, C, D), T,
    method="bilinear")[:4]``, the same operations (generalized bilinear transform, alpha = 1/2), without importing
    scipy.signal.

    Parameters
    ----------
    A, B, C, D : ndarray
        Continuous state space, shapes (n, n), (n, m), (p, n), (p, m).
    T : float
        Sample period (rotor time units r/u_w).

    Returns
    -------
    (Ad, Bd, Cd, Dd) : ndarray
        The discrete state space, the same shapes.
    """
    alpha = 0.5
    ima = np.eye(A.shape[0]) - alpha * T * A
    Ad = scipy.linalg.solve(ima, np.eye(A.shape[0]) + (1.0 - alpha) * T * A)
    Bd = scipy.linalg.solve(ima, T * B)
    Cd = scipy.linalg.solve(ima.transpose(), C.transpose()).transpose()
    Dd = D + alpha * np.dot(C, Bd)
    return Ad, Bd, Cd, Dd


def design_plant(lin: LinearModel, structure: LoopStructure, pade_order: int = 1):
    """Continuous design plant: commanded harmonics -> servos -> vanes -> plant -> measured harmonics, with the
    loop delay ``(d + 1/2) T`` as a Padé term on each input channel.

    Parameters
    ----------
    lin : LinearModel
        The design model at the design flow (n states).
    structure : LoopStructure
        Layout, servos, sample period T and delay d (mc = 2H+1 harmonic channels).
    pade_order : int
        Order of the Padé term (0 = no delay).

    Returns
    -------
    (A, B, C, D), n
        The design plant, states ``[plant (n), servos (2 mc), delay (pade_order mc)]``, input the commanded AGV
        coefficients (rad, mc), output the measured coefficients (flow coefficient, mc); and n.
    """
    mc, n = structure.mc, lin.n_states
    Cy, Dy = structure.plant_io(lin)
    act = structure.actuate @ structure.Cs
    # plant + servo
    A = np.zeros((n + 2 * mc, n + 2 * mc))
    A[:n, :n] = lin.A
    A[:n, n:] = lin.Bz @ act
    A[n:, n:] = structure.As
    B = np.zeros((n + 2 * mc, mc))
    B[n:] = structure.Bs
    C = np.hstack([structure.measure @ Cy, structure.measure @ Dy @ act])
    D = np.zeros((mc, mc))
    if pade_order > 0:
        tau = (structure.settings.delay_samples + 0.5) * structure.settings.sample_period
        Ap, Bp, Cp, Dp = pade_state_space(tau, pade_order)
        k = Ap.shape[0]
        Apd, Bpd, Cpd = (np.kron(np.eye(mc), M) for M in (Ap, Bp, Cp))
        dp = float(np.ravel(Dp)[0])
        N0 = A.shape[0]
        A2 = np.zeros((N0 + k * mc, N0 + k * mc))
        A2[:N0, :N0] = A
        A2[:N0, N0:] = B @ Cpd
        A2[N0:, N0:] = Apd
        B2 = np.vstack([B * dp, Bpd])
        C2 = np.hstack([C, D @ Cpd])
        A, B, C = A2, B2, C2
    return (A, B, C, D), n


def design_lqg(
    settings: ModelSettings,
    compressor: Compressor,
    distortion: Distortion,
    structure: LoopStructure,
    lqg: LQGSettings,
    target: float,
    name: str = "LQG",
) -> LQGDesign:
    """Design the thesis's LQG controller for one distortion (see the module docstring).

    Parameters
    ----------
    settings : ModelSettings
        The model's harmonics and search (the design uses its basic model).
    compressor : Compressor
        The compressor (flattened left of the peak by the tuned slope factor).
    distortion : Distortion
        The inlet distortion of the design.
    structure : LoopStructure
        The loop the controller is designed for and closed around.
    lqg : LQGSettings
        Weights, radius, Kalman bandwidth, controller order, Padé order, slope bounds.
    target : float
        Stall point of the design model (flow coefficient).
    name : str
        Name of the discrete controller.

    Returns
    -------
    LQGDesign
        The reduced controller discretized at the sample period (Tustin), and the design's numbers.
    """
    factor, design_stall = tune_slope(settings, compressor, distortion, target, lqg.slope_bounds)
    phi_d = target * (1.0 + lqg.design_offset_pct / 100.0)
    basic = dataclasses.replace(settings, model="basic")
    lin = basic.linear(ReducedSlopeCompressor.of(compressor, factor), distortion, phi_d)
    (A, B, C, D), n = design_plant(lin, structure, lqg.pade_order)
    # modal reduction of the plant part only (servo and delay states are slow/needed: kept)
    plant_poles = np.linalg.eigvals(lin.A)
    r = lqg.radius

    def keep(lam):
        # a plant mode inside the radius, or any actuator/delay mode (not a plant eigenvalue)
        near_plant = np.min(np.abs(plant_poles - lam)) < 1e-6 * max(1.0, abs(lam))
        return (abs(lam) < r) or not near_plant

    (Ar, Br, Cr, Dr), k = modal_reduce(A, B, C, D, keep)
    n_modes = int(np.sum((np.abs(plant_poles) < r) & (plant_poles.imag >= 0)))
    err = gpq_match((A, B, C, D), (Ar, Br, Cr, Dr), structure.H, lqg.match_to)
    # LQR
    Q = lqg.output_weight * Cr.T @ Cr + lqg.state_weight * np.eye(k)
    R = lqg.input_weight * np.eye(structure.mc)
    Klqr = care_gain(Ar, Br, Q, R)  # control.lqr

    def filt(c):
        G = np.eye(k)
        return care_gain(Ar.T, Cr.T, G @ np.eye(k) @ G.T, c * np.eye(structure.mc)).T  # control.lqe

    target_bw = lqg.kalman_bandwidth

    def wider(logc):  # kalman_bandwidth(...) > target_bw
        L = filt(10.0**logc)
        return _bandwidth_exceeds(Ar, Cr, L, target_bw) if target_bw >= 0 else kalman_bandwidth(Ar, Cr, L) > target_bw

    lo, hi = -8.0, 8.0
    for _ in range(30):  # bandwidth falls as c grows
        mid = 0.5 * (lo + hi)
        if wider(mid):
            lo = mid
        else:
            hi = mid
    c = 10.0 ** (0.5 * (lo + hi))
    L = filt(c)
    bandwidth = kalman_bandwidth(Ar, Cr, L)
    Ac = Ar - Br @ Klqr - L @ Cr + L @ Dr @ Klqr
    Bc, Cc, Dc = L, -Klqr, np.zeros((structure.mc, structure.mc))
    # the full-order LQG on the (unreduced) design model
    # (the basic model's unstable high-harmonic modes, dominant harmonic > H, are untouched by a 0..H loop and
    # left out: the errata's "no meaningful stall point" artefact of the basic model, outside the 3 omega_r circle)
    trivial = np.array(
        [lam for m in lin.modes() if m.dominant_harmonic > structure.H for lam in (m.eigenvalue, np.conj(m.eigenvalue))]
    )
    cl_full = _nontrivial(_close_continuous((A, B, C, D), (Ac, Bc, Cc, Dc)), trivial)
    # controller reduction: keep the slowest modes, at most controller_states states, pairs intact
    lam_c = np.linalg.eigvals(Ac)
    order = np.sort(np.abs(lam_c))
    kmax = min(lqg.controller_states, Ac.shape[0])
    radius_c = order[kmax - 1] * (1 + 1e-9)
    if kmax < order.size and abs(order[kmax] - order[kmax - 1]) < 1e-9 * max(1.0, order[kmax]):
        radius_c = order[kmax - 2] * (1 + 1e-9)  # do not split a conjugate pair
    (Akr, Bkr, Ckr, Dkr), kc = modal_reduce(Ac, Bc, Cc, Dc, lambda lam: abs(lam) <= radius_c)
    cl_red = _nontrivial(_close_continuous((A, B, C, D), (Akr, Bkr, Ckr, Dkr)), trivial)
    T = structure.settings.sample_period
    Ad, Bd, Cd, Dd = tustin(Akr, Bkr, Ckr, Dkr, T)
    ctrl = DiscreteController(Ad, Bd, Cd, Dd, name)
    return LQGDesign(
        ctrl,
        (Akr, Bkr, Ckr, Dkr),
        cl_full,
        factor,
        design_stall,
        phi_d,
        n_modes,
        k,
        Ac.shape[0],
        c,
        bandwidth,
        err,
        cl_red,
    )


def rig_lqg_settings(rig) -> LQGSettings:
    """The LQG design of the rig file's ``control.lqg`` (shared by the control stage and the rig simulator, like
    Table 5.1's ``control.controllers``).

    Parameters
    ----------
    rig : RigConfig
        The rig description (its ``control.lqg`` mapping, :meth:`LQGSettings.from_config`).

    Returns
    -------
    LQGSettings
        The design settings, with the targets per distortion.

    Raises
    ------
    ValueError
        The rig file has no ``control.lqg``, or a field of it is unknown (named with the file).
    """
    where = getattr(rig, "path", None) or "rig"
    cfg = rig["control"].get("lqg")
    if not cfg:
        raise ValueError(f"{where}: control.lqg: missing; the LQG controller is designed from it (section 5.2.1)")
    try:
        return LQGSettings.from_config(dict(cfg))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: {exc}") from None


def design_rig_lqg(
    rig, settings: ModelSettings, compressor: Compressor, distortion: Distortion, label: str, *, max_harmonic: int = 3
) -> LQGDesign:
    """The rig's LQG controller for the distortion ``label`` (a key of ``control.lqg.targets``): designed on the
    rig's 16 hot-wires at x_m and 12 AGVs with the rig's loop (servos, filters, rate, delay).

    Parameters
    ----------
    rig : RigConfig
    settings : ModelSettings (harmonics of the plant the controller will be closed around)
    compressor, distortion : the compressor and the distortion at its nominal screen position
    label : str
    max_harmonic : int, harmonics 0..H sensed and commanded

    Returns
    -------
    LQGDesign
        The design (:func:`design_lqg`) for the target ``control.lqg.targets[label]``.

    Raises
    ------
    ValueError
        No target for ``label`` (naming the file and the known labels), or see :func:`rig_lqg_settings`.
    """
    from analysis.control.controllers import Layout
    from analysis.control.loop import LoopSettings

    lq = rig_lqg_settings(rig)
    if label not in lq.targets:
        raise ValueError(
            f"{getattr(rig, 'path', None) or 'rig'}: control.lqg.targets has no distortion '{label}'; "
            f"known: {sorted(lq.targets)}"
        )
    layout = Layout(
        "rig",
        np.asarray(rig.hotwire_angles_deg, float),
        np.asarray(rig.vane_angles_deg, float),
        "measurement",
        float(rig["agvs"]["spacing_deg"]),
    )
    structure = LoopStructure(layout, LoopSettings.from_rig(rig), settings.n_perturbation, max_harmonic)
    return design_lqg(settings, compressor, distortion, structure, lq, float(lq.targets[label]))


def _nontrivial(lam: np.ndarray, trivial: np.ndarray) -> np.ndarray:
    if trivial.size == 0:
        return lam
    d = np.min(np.abs(lam[:, None] - trivial[None, :]), axis=1)
    return lam[d > 1e-6 * np.maximum(1.0, np.abs(lam))]


def _close_continuous(plant, ctrl) -> np.ndarray:
    """Eigenvalues of the continuous loop ``u = K(s) y`` (positive feedback of the controller's output)."""
    A, B, C, D = plant
    Ak, Bk, Ck, Dk = ctrl
    M = np.linalg.inv(np.eye(D.shape[0]) - Dk @ D)
    # u = Ck xk + Dk y, y = C x + D u  ->  u = M (Ck xk + Dk C x)
    Acl = np.block([[A + B @ M @ Dk @ C, B @ M @ Ck], [Bk @ (C + D @ M @ Dk @ C), Ak + Bk @ D @ M @ Ck]])
    return np.linalg.eigvals(Acl)
