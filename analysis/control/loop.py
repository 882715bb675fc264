"""The closed loop of the model (issue 10, item 2): XHG plant + AGV servos + anti-alias filters + DAQ + delay.

Loop, as the rig has it (thesis §2.3, §5.2.5)::

    command c (harmonics 0..H, held over one DAQ period T) -> F_na^-1 (n_a vanes) -> servos (2nd order, ~2 omega_r)
    -> piecewise-constant vane pattern (M_v) -> plant (z-form, Eqs. 3.50-3.51) -> flow at the sensor station
    -> n_s sensors -> sensor DFT F_ns -> anti-alias filters (4th-order Bessel) -> sampled every T
    -> controller (constant K, or a discrete dynamic controller) -> c, applied ``delay`` samples later.

The servos and filters are identical on every channel and linear, so they commute with the static DFT and
synthesis matrices: they are placed on the 2H+1 harmonic channels (exactly the same loop as per-sensor filters
and per-vane servos, with fewer states). Nominal servos (no amplifier mismatch, the simulator draws one).

Two representations:

* :func:`discrete_loop` — exact sampled-data loop: the continuous part discretized with a zero-order hold
  over ``T`` (augmented matrix exponential), the controller in discrete time, ``delay`` samples of
  computation delay (the rig: 1). Continuous-time eigenvalues ``lambda = log(z) / T`` (rotor frequencies;
  the growth rate ``log|z| / T`` is exact, frequencies above ``pi / T`` alias).
* :func:`pade_loop` — continuous time, with the hold and the delay replaced by a delay of ``(delay + 1/2) T``
  in a Padé approximant of stated order (constant-gain controllers only).

Time is nondimensional (``tau = t u_w / r``), so one DAQ period is ``T = (u_w / r) / f_DAQ``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from analysis import fourier
from analysis.control.controllers import Controller, Layout, actuator_synthesis, sensor_dft
from analysis.model import memo
from analysis.model.linear import LinearModel
from analysis.rigdata.description import vane_coefficient_matrix

__all__ = [
    "LoopSettings",
    "DiscreteController",
    "LoopStructure",
    "ClosedLoop",
    "discrete_loop",
    "pade_loop",
    "rotate_plant",
    "pade_state_space",
    "loop_growth_rate",
    "root_locus",
    "sample",
    "close_sampled",
]


@dataclass(frozen=True)
class LoopSettings:
    """The real loop's dynamics (from the rig file: ``control``, ``agvs``, ``hotwires.anti_alias``, ``nominal``).

    Attributes
    ----------
    sample_period : float
        DAQ/control period ``T`` in nondimensional time.
    delay_samples : int
        Computation delay, samples (thesis: one).
    servo_omega_n : float
        Servo natural frequency, rad per unit ``tau`` (from the -3 dB bandwidth and damping).
    servo_damping : float
    filter_order : int
        Bessel anti-alias filter order (0 = no filter).
    filter_cutoff : float
        -3 dB cut-off, rad per unit ``tau``.
    limit_rad : float
        Vane deflection limit (used by the saturation study only).
    """

    sample_period: float
    delay_samples: int = 1
    servo_omega_n: float = 2.0
    servo_damping: float = 0.7
    filter_order: int = 4
    filter_cutoff: float = 31.4
    limit_rad: float = np.deg2rad(15.0)

    @classmethod
    def from_rig(cls, rig, **overrides) -> "LoopSettings":
        """From a :class:`analysis.rigdata.description.RigConfig`; keyword overrides (e.g. ``delay_samples=0``).

        Parameters
        ----------
        rig : RigConfig
            Reads ``control.rate_hz`` (Hz) and ``control.computational_delay_samples``; ``agvs.servo_damping``,
            ``agvs.servo_bandwidth_rotor_freq`` (the servo's -3 dB bandwidth in rotor frequencies) and
            ``agvs.deflection_limit_deg`` (deg); ``hotwires.anti_alias.order`` and ``.cutoff_hz`` (Hz); times
            are made nondimensional with ``rig.time_scale_s`` (s) and ``rig.rotor_frequency_hz`` (Hz).
        **overrides
            Fields of :class:`LoopSettings` replacing the rig's (the config's ``control.loop_overrides``:
            ``delay_samples``, ``filter_order``).

        Returns
        -------
        LoopSettings
            Sample period and servo and filter frequencies in rotor time units (rad per unit tau).
        """
        ts = rig.time_scale_s
        rate = float(rig["control"]["rate_hz"])
        a = rig["agvs"]
        z = float(a["servo_damping"])
        bw = 2 * np.pi * rig.rotor_frequency_hz * float(a["servo_bandwidth_rotor_freq"])
        ratio = np.sqrt(1 - 2 * z**2 + np.sqrt((1 - 2 * z**2) ** 2 + 1))  # -3 dB bandwidth / omega_n
        aa = rig["hotwires"]["anti_alias"]
        vals = dict(
            sample_period=(1.0 / rate) / ts,
            delay_samples=int(rig["control"]["computational_delay_samples"]),
            servo_omega_n=bw / ratio * ts,
            servo_damping=z,
            filter_order=int(aa["order"]),
            filter_cutoff=2 * np.pi * float(aa["cutoff_hz"]) * ts,
            limit_rad=np.deg2rad(float(a["deflection_limit_deg"])),
        )
        vals.update(overrides)
        return cls(**vals)


@dataclass(frozen=True)
class DiscreteController:
    """A discrete-time controller on the sampled harmonic coefficients (period ``T``)::

        xk[k+1] = Ak xk[k] + Bk y[k],   v[k] = Ck xk[k] + Dk y[k]

    ``y`` = the 2H+1 filtered measured coefficients, ``v`` = the 2H+1 commanded AGV coefficients (rad).
    """

    Ak: np.ndarray
    Bk: np.ndarray
    Ck: np.ndarray
    Dk: np.ndarray
    name: str = ""

    @classmethod
    def static(cls, controller: Controller, gain: float = 1.0) -> "DiscreteController":
        """A constant-gain controller as a discrete controller without states (``v[k] = Dk y[k]``).

        Parameters
        ----------
        controller : Controller
            Complex-harmonic gain ``K`` on harmonics 0..H.
        gain : float
            Factor on every gain (dimensionless; root loci).

        Returns
        -------
        DiscreteController
            ``Dk = gain * controller.real()``, shape (2H+1, 2H+1) (AGV rad per flow coefficient); no states.
        """
        D = gain * controller.real()
        m = D.shape[0]
        return cls(np.zeros((0, 0)), np.zeros((0, m)), np.zeros((m, 0)), D, controller.name)

    @property
    def n_states(self) -> int:
        return self.Ak.shape[0]

    def on_sensors(self, sensor_angles_deg, actuator_angles_deg, *, name: str = "sensors") -> "DiscreteController":
        """The same controller between the individual sensors and vanes (Eqs. 5.4-5.6 applied to ``Bk, Ck, Dk``).

        ``y = F_ns s`` (sensor DFT of the ``n_s`` readings ``s``) and the vane deflections ``F_na^-1 v``, so
        ``Bk F_ns``, ``F_na^-1 Ck``, ``F_na^-1 Dk F_ns``; for a constant-gain controller ``F_na^-1 Dk F_ns = K'``
        (:func:`analysis.control.controllers.k_prime`).

        Parameters
        ----------
        sensor_angles_deg, actuator_angles_deg : array_like, shapes (n_s,) and (n_a,)
            Angles (deg) of the sensors (equally spaced) and of the vanes, as for
            :func:`analysis.control.controllers.k_prime`; ``name`` names the layout in its error messages.
        name : str

        Returns
        -------
        DiscreteController with ``Bk`` (nk, n_s), ``Ck`` (n_a, nk), ``Dk`` (n_a, n_s), radians per flow coefficient.
        """
        H = (self.Dk.shape[0] - 1) // 2
        F = sensor_dft(sensor_angles_deg, H, name=name)
        S = actuator_synthesis(actuator_angles_deg, H)
        return DiscreteController(self.Ak, self.Bk @ F, S @ self.Ck, S @ self.Dk @ F, self.name)


class LoopStructure:
    """The parts of the loop that do not depend on the operating point (layout, servos, filters), built once.

    Parameters
    ----------
    layout : Layout
    settings : LoopSettings
    n_perturbation : int
        Harmonics ``N`` of the plant.
    max_harmonic : int
        Highest harmonic the controller senses and commands (``H``).
    """

    def __init__(self, layout: Layout, settings: LoopSettings, n_perturbation: int, max_harmonic: int = 3):
        layout.check(max_harmonic)
        self.layout, self.settings = layout, settings
        self.N, self.H = int(n_perturbation), int(max_harmonic)
        m, mc = fourier.n_coefficients(self.N), fourier.n_coefficients(self.H)
        self.m, self.mc = m, mc
        th_s = np.deg2rad(layout.sensor_angles_deg)
        # plant-output coefficients -> measured harmonics (with the aliasing of the discrete sensors)
        self.measure = sensor_dft(layout.sensor_angles_deg, self.H, name=layout.name) @ fourier.synthesis_matrix(
            self.N, th_s
        )
        # commanded harmonics -> vane deflections -> AGV coefficients of the piecewise-constant pattern
        Mv = vane_coefficient_matrix(layout.actuator_angles_deg, self.N, layout.actuator_sector_deg)
        self.actuate = Mv @ actuator_synthesis(layout.actuator_angles_deg, self.H)
        w, z = settings.servo_omega_n, settings.servo_damping
        self.As = np.kron(np.eye(mc), np.array([[0.0, 1.0], [-w * w, -2 * z * w]]))
        self.Bs = np.kron(np.eye(mc), np.array([[0.0], [w * w]]))
        self.Cs = np.kron(np.eye(mc), np.array([[1.0, 0.0]]))  # servo position, rad
        if settings.filter_order > 0:
            self.Af, self.Bf, self.Cf = anti_alias_state_space(settings.filter_order, settings.filter_cutoff)
        else:
            self.Af, self.Bf, self.Cf = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0))
        self.nf = self.Af.shape[0]

    def plant_io(self, lin: LinearModel):
        """``(Cy, Dy)``: flow coefficients at the layout's station from the z-form state and AGV input.

        Parameters
        ----------
        lin : LinearModel
            The plant at one operating point, with the loop's N harmonics.

        Returns
        -------
        Cy : ndarray, shape (m, n_states)
            Flow-coefficient coefficients (m = 2N+1) per plant state: the output ``C`` at x_m (``measurement``)
            or dphi^(3) behind rotor 1 (``rotor1``).
        Dy : ndarray, shape (m, m)
            Their feedthrough from the AGV coefficients (per rad): ``Dz``, or the first m rows of ``E``.

        Raises
        ------
        ValueError
            The plant keeps a different number of harmonics than the loop was built for.
        """
        if lin.n_harmonics != self.N:
            raise ValueError(f"the plant keeps {lin.n_harmonics} harmonics; the loop was built for {self.N}")
        if self.layout.station == "measurement":
            return lin.C, lin.Dz
        # behind rotor 1: dphi^(3) = z[:m] + E[:m] g (z = x - E g)
        Cy = np.zeros((self.m, lin.n_states))
        Cy[:, : self.m] = np.eye(self.m)
        return Cy, lin.E[: self.m]

    def continuous(self, lin: LinearModel):
        """Continuous part ``x' = Ac x + Bc c``, measured ``y = Cm x`` (filtered harmonics).

        State ``[plant z (n), servos (2 mc), filters (nf mc)]``; input the commanded coefficients ``c`` (mc).

        Parameters
        ----------
        lin : LinearModel
            The plant at one operating point (n states, the loop's N harmonics).

        Returns
        -------
        Ac : ndarray, shape (n + 2 mc + nf mc, n + 2 mc + nf mc)
            State matrix (per unit tau); mc = 2H+1 commanded harmonics, nf the filter order.
        Bc : ndarray, shape (n + 2 mc + nf mc, mc)
            Input matrix of the commanded AGV coefficients (rad).
        Cm : ndarray, shape (mc, n + 2 mc + nf mc)
            The filtered measured harmonic coefficients (flow coefficient).
        """
        n, mc, nf = lin.n_states, self.mc, self.nf
        Cy, Dy = self.plant_io(lin)
        ip, is_, if_ = slice(0, n), slice(n, n + 2 * mc), slice(n + 2 * mc, n + 2 * mc + nf * mc)
        N = n + 2 * mc + nf * mc
        Ac = np.zeros((N, N))
        Bc = np.zeros((N, mc))
        Cm = np.zeros((mc, N))
        act = self.actuate @ self.Cs  # servo states -> AGV coefficients
        Ac[ip, ip] = lin.A
        Ac[ip, is_] = lin.Bz @ act
        Ac[is_, is_] = self.As
        Bc[is_] = self.Bs
        if nf:
            Ac[if_, ip] = np.kron(self.measure @ Cy, self.Bf)
            Ac[if_, is_] = np.kron(self.measure @ Dy @ act, self.Bf)
            Ac[if_, if_] = np.kron(np.eye(mc), self.Af)
            Cm[:, if_] = np.kron(np.eye(mc), self.Cf)
        else:
            Cm[:, ip] = self.measure @ Cy
            Cm[:, is_] = self.measure @ Dy @ act
        return Ac, Bc, Cm


#: The loop's anti-alias filters whose coefficients ``(b, a)`` are tabled, bit for bit as
#: ``scipy.signal.bessel(order, cutoff, analog=True, norm="mag")`` returns them (``float.hex``; keys: order and
#: ``LoopSettings.filter_cutoff.hex()``, rad per unit tau): the rig file's 4th-order 200 Hz Bessel filter.
#: ``tests/control/test_C_loop_filter.py`` checks them against SciPy. A loop with this filter is built without
#: importing :mod:`scipy.signal` (about 1 s of CPU); any other filter is designed by SciPy.
_ANTI_ALIAS = {
    (4, "0x1.3f770e9584ba5p+2"): (
        ("0x1.980e8b660938ep+11",),
        (
            "0x1.0000000000000p+0",
            "0x1.79cfc6770da8bp+4",
            "0x1.f5d375a8af5c2p+7",
            "0x1.599dfe56e3ef0p+10",
            "0x1.980e8b6609387p+11",
        ),
    ),
}


def anti_alias_state_space(order: int, cutoff: float):
    """State space of the analog Bessel anti-alias filter (one channel), as ``scipy.signal.tf2ss`` of
    ``scipy.signal.bessel(order, cutoff, btype="low", analog=True, norm="mag")``.

    Parameters
    ----------
    order : int
        Filter order (> 0).
    cutoff : float
        The -3 dB frequency (rad per unit tau).

    Returns
    -------
    Af : ndarray, shape (order, order)
    Bf : ndarray, shape (order, 1)
    Cf : ndarray, shape (1, order)
        The controllable canonical form (no feedthrough); tabled filters (:data:`_ANTI_ALIAS`) without SciPy.
    """
    known = _ANTI_ALIAS.get((int(order), float(cutoff).hex()))
    if known is None:
        import scipy.signal  # here: the package is slow to import

        b, a = scipy.signal.bessel(order, cutoff, btype="low", analog=True, norm="mag")
        Af, Bf, Cf, _ = scipy.signal.tf2ss(b, a)
        return Af, Bf, Cf
    b, a = (np.array([float.fromhex(v) for v in c]) for c in known)
    # tf2ss's form for a monic denominator and a constant numerator: companion first row -a[1:], C = [0 .. b0]
    Af = np.vstack([-a[None, 1:], np.eye(order - 1, order)])
    Bf = np.eye(order, 1)
    Cf = np.zeros((1, order))
    Cf[0, -1] = b[0]
    return Af, Bf, Cf


@dataclass
class ClosedLoop:
    """A closed loop: its matrix and eigenvalues.

    Attributes
    ----------
    matrix : ndarray
        Discrete: ``x[k+1] = matrix x[k]``; continuous (Padé): ``x' = matrix x``.
    kind : {"discrete", "pade"}
    sample_period : float
    eigenvalues : ndarray complex
        Continuous-time equivalents, rotor frequencies, sorted by decreasing real part.
    """

    matrix: np.ndarray
    kind: str
    sample_period: float
    eigenvalues: np.ndarray

    @property
    def growth_rate(self) -> float:
        """Largest real part of the closed-loop eigenvalues (rotor frequencies)."""
        return float(self.eigenvalues.real.max())


def _eig_ct(Z: np.ndarray, T: float) -> np.ndarray:
    z = scipy.linalg.eigvals(Z, check_finite=False, overwrite_a=True)
    mag = np.maximum(np.abs(z), 1e-300)
    lam = (np.log(mag) + 1j * np.angle(z)) / T
    return lam[np.argsort(-lam.real)]


def discrete_loop(
    lin: LinearModel,
    structure: LoopStructure,
    controller: DiscreteController | Controller | None,
    *,
    gain: float = 1.0,
    eigenvalues: bool = True,
) -> ClosedLoop:
    """The exact sampled-data closed loop.

    Parameters
    ----------
    lin : LinearModel, the plant (XHG or basic) at one operating point
    structure : LoopStructure
    controller : DiscreteController, Controller (constant gain) or None (open loop)
    gain : float, multiplies a constant-gain controller (root loci)
    eigenvalues : bool
        Compute the eigenvalues (False: only the matrix, ``eigenvalues`` empty).

    Returns
    -------
    ClosedLoop (kind "discrete")
    """
    if controller is None:
        controller = DiscreteController(
            np.zeros((0, 0)),
            np.zeros((0, structure.mc)),
            np.zeros((structure.mc, 0)),
            np.zeros((structure.mc, structure.mc)),
            "none",
        )
    elif isinstance(controller, Controller):
        if controller.max_harmonic != structure.H:
            raise ValueError(
                f"controller '{controller.name}' acts on harmonics 0..{controller.max_harmonic}; the loop "
                f"senses 0..{structure.H}"
            )
        controller = DiscreteController.static(controller, gain)
    return close_sampled(sample(lin, structure), structure, controller, eigenvalues=eigenvalues)


@memo.memoise("sample")  # inside a fat job once per plant object and loop: several controllers close the same plants
def sample(lin: LinearModel, structure: LoopStructure):
    """Zero-order-hold discretization of the continuous part over one period: ``(Phi, Gamma, Cm)``.

    Parameters
    ----------
    lin : LinearModel
        The plant at one operating point.
    structure : LoopStructure
        The loop (its ``settings.sample_period`` T, nondimensional time).

    Returns
    -------
    Phi : ndarray, shape (nc, nc)
        ``e^{Ac T}``, nc the states of :meth:`LoopStructure.continuous`.
    Gamma : ndarray, shape (nc, mc)
        ``int_0^T e^{Ac s} ds Bc``: the effect of a command held over the period.
    Cm : ndarray, shape (mc, nc)
        The measured (filtered) harmonic coefficients.
    """
    T = structure.settings.sample_period
    Ac, Bc, Cm = structure.continuous(lin)
    nc, mc = Ac.shape[0], structure.mc
    M = np.zeros((nc + mc, nc + mc))
    M[:nc, :nc] = Ac * T
    M[:nc, nc:] = Bc * T
    E = scipy.linalg.expm(M)
    return E[:nc, :nc], E[:nc, nc:], Cm


def close_sampled(
    sampled, structure: LoopStructure, controller: DiscreteController, *, eigenvalues: bool = True
) -> ClosedLoop:
    """Close the sampled continuous part ``(Phi, Gamma, Cm)`` (:func:`sample`) with a discrete controller
    and ``structure.settings.delay_samples`` samples of computation delay.

    Parameters
    ----------
    sampled : tuple of ndarray
        ``(Phi, Gamma, Cm)`` from :func:`sample`.
    structure : LoopStructure
        The loop (sample period, delay d in samples, mc = 2H+1).
    controller : DiscreteController
        Its feedthrough ``Dk`` must be (mc, mc).
    eigenvalues : bool
        Compute the eigenvalues (False: only the matrix).

    Returns
    -------
    ClosedLoop
        Kind "discrete": state ``[plant, servos, filters (nc); controller (nk); d delayed commands (d mc)]``,
        eigenvalues as continuous-time equivalents ``log(z) / T`` (rotor frequencies).
    """
    Phi, Gam, Cm = sampled
    mc = structure.mc
    if controller.Dk.shape != (mc, mc):
        raise ValueError(
            f"controller '{controller.name}': feedthrough Dk must be ({mc}, {mc}); found {controller.Dk.shape}"
        )
    T, d = structure.settings.sample_period, int(structure.settings.delay_samples)
    nc = Phi.shape[0]
    nk = controller.n_states
    Ak, Bk, Ck, Dk = controller.Ak, controller.Bk, controller.Ck, controller.Dk
    # state [xc (nc), xk (nk), c_1 .. c_d (d mc: c_1 = the command applied now, c_d the newest)]
    ntot = nc + nk + d * mc
    Z = np.zeros((ntot, ntot))
    ic, ik = slice(0, nc), slice(nc, nc + nk)
    Z[ik, ic] = Bk @ Cm
    Z[ik, ik] = Ak
    if d == 0:
        Z[ic, ic] = Phi + Gam @ Dk @ Cm
        Z[ic, ik] = Gam @ Ck
    else:
        c = [slice(nc + nk + j * mc, nc + nk + (j + 1) * mc) for j in range(d)]
        Z[ic, ic] = Phi
        Z[ic, c[0]] = Gam
        for j in range(d - 1):
            Z[c[j], c[j + 1]] = np.eye(mc)
        Z[c[-1], ic] = Dk @ Cm
        Z[c[-1], ik] = Ck
    lam = _eig_ct(Z.copy(), T) if eigenvalues else np.empty(0, complex)
    return ClosedLoop(Z, "discrete", T, lam)


def pade_state_space(tau: float, order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """State space of the Padé approximation of the delay ``e^{-s tau}`` (one channel): ``control.pade(tau,
    order)`` put in controller canonical form as ``scipy.signal.tf2ss`` does, the same numbers without importing
    either package (~2.5 s of CPU: python-control imports scipy.signal and scipy.stats).

    Parameters
    ----------
    tau : float
        The delay (rotor time units r/u_w), > 0.
    order : int
        Order of the approximation (numerator and denominator degree), >= 1.

    Returns
    -------
    (A, B, C, D) : ndarray
        Shapes (order, order), (order, 1), (1, order), (1, 1).
    """
    if not (tau > 0 and order >= 1):
        raise ValueError(f"a Pade delay needs tau > 0 and order >= 1; got {tau}, {order}")
    n = int(order)
    # control.pade (Golub & van Loan, Alg. 11.3.1), numerator degree = n: the same operations in the same order
    num, den = [0.0] * (n + 1), [0.0] * (n + 1)
    num[-1] = den[-1] = 1.0
    cn = cd = 1.0
    for k in range(1, n + 1):
        cn *= -tau * (n - k + 1) / (n + n - k + 1) / k
        num[n - k] = cn
    for k in range(1, n + 1):
        cd *= tau * (n - k + 1) / (n + n - k + 1) / k
        den[n - k] = cd
    num = np.array([c / den[0] for c in num])[None, :]
    den = np.array([c / den[0] for c in den])
    # scipy.signal.tf2ss: den[0] is 1 here, so its normalisation divides by 1
    num, den = num / den[0], den / den[0]
    A = np.r_[-np.array([den[1:]]), np.eye(n - 1, n)]
    B = np.eye(n, 1)
    C = num[:, 1:] - np.outer(num[:, 0], den[1:])
    D = np.atleast_2d(num[:, 0]).reshape((C.shape[0], B.shape[1]))
    return A, B, C, D


def pade_loop(
    lin: LinearModel, structure: LoopStructure, controller: Controller, *, gain: float = 1.0, order: int = 3
) -> ClosedLoop:
    """Continuous closed loop with the hold and the computation delay as a Padé delay of ``(d + 1/2) T``.

    The zero-order hold is ``(1 - e^{-sT})/(sT) ~ e^{-sT/2}``; with ``d`` samples of delay the loop delay is
    ``(d + 1/2) T``, approximated by ``control.pade`` of the given order on every harmonic channel. The
    sampler's aliasing is not represented (it is in :func:`discrete_loop`).

    Parameters
    ----------
    lin : LinearModel
        The plant at one operating point.
    structure : LoopStructure
        The loop (servos, filters, sample period T and delay d).
    controller : Controller
        Constant-gain controller on harmonics 0..H.
    gain : float
        Factor on every gain (dimensionless).
    order : int
        Order of the Padé approximation of the delay.

    Returns
    -------
    ClosedLoop
        Kind "pade": ``x' = matrix x``, eigenvalues (rotor frequencies) sorted by decreasing real part.
    """
    mc = structure.mc
    Kr = gain * controller.real()
    tau_d = (structure.settings.delay_samples + 0.5) * structure.settings.sample_period
    Ap, Bp, Cp, Dp = pade_state_space(tau_d, order)
    Ac, Bc, Cm = structure.continuous(lin)
    nc, npd = Ac.shape[0], Ap.shape[0]
    # delay states per channel: xd' = Ap xd + Bp v, c = Cp xd + Dp v, v = Kr Cm x
    Apd, Bpd, Cpd = np.kron(np.eye(mc), Ap), np.kron(np.eye(mc), Bp), np.kron(np.eye(mc), Cp)
    Dpd = float(Dp.ravel()[0]) * np.eye(mc)
    A = np.zeros((nc + npd * mc, nc + npd * mc))
    A[:nc, :nc] = Ac + Bc @ Dpd @ Kr @ Cm
    A[:nc, nc:] = Bc @ Cpd
    A[nc:, :nc] = Bpd @ Kr @ Cm
    A[nc:, nc:] = Apd
    lam = scipy.linalg.eigvals(A, check_finite=False)
    return ClosedLoop(A, "pade", structure.settings.sample_period, lam[np.argsort(-lam.real)])


def root_locus(lin: LinearModel, structure: LoopStructure, controller: Controller, gains) -> np.ndarray:
    """Closed-loop eigenvalues for every gain factor (Fig. 5.5: 0 = open loop -> 1 = the experimental gains).

    The plant, servos and filters are discretized once and the closed-loop matrix is built once: the gain scales
    only the rows of the newest command (``Dk Cm``), so the loops of all gains are one stacked array and one
    batched eigenvalue call (numpy loops over the gains in C).

    Parameters
    ----------
    lin : LinearModel
        The plant at one operating point.
    structure : LoopStructure
        The loop (layout, servos, filters, sample period, delay).
    controller : Controller
        Constant-gain controller on harmonics 0..H.
    gains : array_like, shape (n_gain,), factors multiplying every entry of ``K``

    Returns
    -------
    ndarray, complex, shape (n_gain, n_eig): continuous-time eigenvalues (rotor frequencies), each row sorted by
    decreasing real part.
    """
    sampled = sample(lin, structure)
    gains = np.atleast_1d(np.asarray(gains, float))
    d = int(structure.settings.delay_samples)
    if d == 0:  # the gain is inside Phi + Gam Dk Cm: one loop per gain
        return np.vstack(
            [close_sampled(sampled, structure, DiscreteController.static(controller, g)).eigenvalues for g in gains]
        )
    Z = close_sampled(sampled, structure, DiscreteController.static(controller, 1.0), eigenvalues=False).matrix
    nc, mc = sampled[0].shape[0], structure.mc
    newest = slice(nc + (d - 1) * mc, nc + d * mc)  # rows c_d = Dk Cm x (no controller states)
    Zs = np.repeat(Z[None], gains.size, axis=0)
    Zs[:, newest, :nc] *= gains[:, None, None]
    z = np.linalg.eigvals(Zs)
    T = structure.settings.sample_period
    lam = (np.log(np.maximum(np.abs(z), 1e-300)) + 1j * np.angle(z)) / T
    return np.take_along_axis(lam, np.argsort(-lam.real, axis=1, kind="stable"), axis=1)


def loop_growth_rate(lin: LinearModel, structure: LoopStructure, controller, *, gain: float = 1.0) -> float:
    """Largest growth rate of the exact discrete closed loop (rotor frequencies).

    Parameters
    ----------
    lin : LinearModel
        The plant at one operating point.
    structure : LoopStructure
        The loop.
    controller : DiscreteController, Controller or None
        None = open loop.
    gain : float
        Factor on a constant-gain controller (dimensionless).

    Returns
    -------
    float
        Largest real part of the closed-loop eigenvalues (rotor frequencies; > 0 = unstable).
    """
    return discrete_loop(lin, structure, controller, gain=gain).growth_rate


def rotate_plant(lin: LinearModel, theta_o_deg: float) -> LinearModel:
    """The plant with sensors and actuators turned by ``theta_o`` = the screen turned by ``-theta_o`` (Eq. 5.7).

    Every coefficient vector (flow, loss states, inputs, outputs, inlet total pressure) is rotated by
    :func:`analysis.control.controllers.rotation_matrix`; in the complex harmonics 0..3 this is
    ``G^theta_o = P G P^-1`` with ``P = diag(e^{-i n theta_o})`` (the thesis's Eq. 5.7 with its opposite sign
    convention). ``theta_o = 0`` and ``360`` give the identity.

    Parameters
    ----------
    lin : LinearModel
        The plant at one operating point.
    theta_o_deg : float
        Offset theta_o of sensors and actuators (deg).

    Returns
    -------
    LinearModel
        The rotated plant (same shapes; its eigenvalues are the unrotated plant's).
    """
    from dataclasses import replace

    from analysis.control.controllers import rotation_matrix

    N, m = lin.n_harmonics, fourier.n_coefficients(lin.n_harmonics)
    P = rotation_matrix(N, theta_o_deg)
    n_blocks = (lin.n_states - 1) // m
    T = scipy.linalg.block_diag(*([P] * n_blocks), np.eye(lin.n_states - n_blocks * m))
    Pw = scipy.linalg.block_diag(P, np.eye(lin.G.shape[1] - m))
    return replace(
        lin,
        A=T @ lin.A @ T.T,
        B=T @ lin.B @ P.T,
        E=T @ lin.E @ P.T,
        C=P @ lin.C @ T.T,
        D=P @ lin.D @ P.T,
        G=T @ lin.G @ Pw.T,
        _eig=None,
    )
