"""Controllers as data (thesis §5.2, Table 5.1, Eqs. 5.1–5.6) and the sensor/actuator layouts.

Sign convention (one, :mod:`analysis.fourier`, thesis Eq. 3.75): a real function of the annulus angle is
``f(theta) = f0 + sum_n c_n cos(n theta) + s_n sin(n theta) = Re sum_n f_n e^{-i n theta}`` with the complex
harmonic ``f_n = c_n + i s_n``. A constant-gain controller is a complex matrix ``K`` (harmonics 0..H) with

    gamma_p = sum_q K[p, q] phi_q,      K[p, q] = |k_pq| e^{+i beta_pq}          (Eq. 5.3, our sign)

(``gamma_0`` is the real part). The physical DF law Eq. 5.1, ``dgamma(theta) = k dphi(theta - beta)``, is
in this convention ``gamma_n = k e^{+i n beta} phi_n``: Eq. 5.2 is printed as ``e^{-i n beta}`` in the
opposite convention; we define it once, from Eq. 5.1, so that DF's ``beta_nn = n beta`` and HF's
``beta_nn`` (Eq. 5.3) are spatial phase leads in the direction of rotor rotation. Gains are in AGV radians
per unit flow coefficient at the sensor station (Table 5.1 value times ``gain_scale``).

Implementation (Eqs. 5.4–5.6): ``K' = F_na^-1 K F_ns`` maps the ``n_s`` sensor perturbations to the ``n_a``
vane deflections; ``F_ns`` is the sensor DFT (:func:`analysis.fourier.harmonics_from_sensors`), ``F_na^-1``
the synthesis at the vane angles.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from analysis import fourier

__all__ = [
    "Controller",
    "Layout",
    "controller_from_spec",
    "controllers_from_config",
    "layouts_from_config",
    "real_gain",
    "sensor_dft",
    "actuator_synthesis",
    "k_prime",
    "controller_matrices",
    "rotation_matrix",
    "STATIONS",
]

#: Sensor stations: ``measurement`` = the model output at x_m (upstream hot-wires, Eq. 3.48);
#: ``rotor1`` = behind rotor 1, the compressor-face flow dphi^(3) (axial velocity is continuous through the
#: semi-actuator disk, so the flow between rotor 1 and stator 1 is the state dphi^(3)).
STATIONS = ("measurement", "rotor1")

_KEY = re.compile(r"^([kb])(\d)(\d)$")


@dataclass(frozen=True)
class Controller:
    """A constant-gain harmonic controller.

    Attributes
    ----------
    name : str
    K : ndarray, complex, shape (H+1, H+1)
        ``gamma_p = sum_q K[p, q] phi_q`` (radians per flow coefficient), harmonics 0..H.
    description : str
    """

    name: str
    K: np.ndarray
    description: str = ""

    @property
    def max_harmonic(self) -> int:
        return self.K.shape[0] - 1

    @property
    def uses_coupling(self) -> bool:
        """True if ``K`` has off-diagonal entries (a controller that relies on the harmonic coupling)."""
        off = self.K - np.diag(np.diag(self.K))
        return bool(np.any(np.abs(off) > 0))

    def scaled(self, factor: float) -> "Controller":
        """The controller with every gain multiplied by ``factor`` (root loci: 0 -> 1).

        Parameters
        ----------
        factor : float
            Gain factor (dimensionless; 0 = open loop, 1 = the controller's gains).

        Returns
        -------
        Controller
            Same name and description, ``K`` times ``factor``.
        """
        return Controller(self.name, self.K * float(factor), self.description)

    def rotated(self, theta_o_deg: float) -> "Controller":
        """``P(-theta_o) K P(theta_o)`` in complex harmonics: the controller seen by the nominal plant when
        sensors and actuators are turned by ``theta_o`` (Eq. 5.7 moved onto the controller).

        Parameters
        ----------
        theta_o_deg : float
            Offset theta_o of sensors and actuators (deg, positive in the direction of rotor rotation).

        Returns
        -------
        Controller
            Same name and description, ``K[p, q]`` times ``e^{i (p - q) theta_o}``.
        """
        n = np.arange(self.K.shape[0])
        d = np.exp(-1j * n * np.deg2rad(theta_o_deg))
        return Controller(self.name, np.conj(d)[:, None] * self.K * d[None, :], self.description)

    def real(self) -> np.ndarray:
        """Real gain on coefficient vectors ``[f0, c1, s1, ...]``, :func:`real_gain` of ``K``.

        Returns
        -------
        ndarray, shape (2H+1, 2H+1)
            AGV rad per flow coefficient, on the real harmonic coefficients.
        """
        return real_gain(self.K)


def controller_from_spec(
    name: str, spec: dict, *, gain_scale: float = 1.0, max_harmonic: int = 3, source: str = "controllers"
) -> Controller:
    """A :class:`Controller` from a Table 5.1 style mapping ``{k11: 5.0, b11: 36.0, ...}``.

    Parameters
    ----------
    name : str
    spec : dict
        ``kpq`` = gain |k_pq|, ``bpq`` = spatial phase beta_pq in degrees (default 0), p, q in 0..H; or
        ``K``: a nested list (H+1)x(H+1) of ``[magnitude, phase_deg]`` pairs or numbers.
    gain_scale : float
        Multiplies every gain (units, see the module docstring).
    max_harmonic : int
        H.
    source : str
        Named in error messages (e.g. the config file and section).

    Returns
    -------
    Controller
        ``K`` of shape (H+1, H+1), ``K[p, q] = gain_scale |k_pq| e^{+i beta_pq}``; the spec's ``description``
        (or "").

    Raises
    ------
    ValueError
        Unknown keys, harmonic indices above H, a phase without a gain, or a ``K`` of the wrong shape.
    """
    H = int(max_harmonic)
    if not isinstance(spec, dict):
        raise ValueError(f"{source}.{name}: expected a mapping of gains (k11, b11, ...); found {type(spec).__name__}")
    if "K" in spec:
        arr = np.asarray(spec["K"], dtype=float) if not np.iscomplexobj(spec["K"]) else np.asarray(spec["K"])
        if arr.ndim == 3 and arr.shape[-1] == 2:
            arr = arr[..., 0] * np.exp(1j * np.deg2rad(arr[..., 1]))
        if arr.shape != (H + 1, H + 1):
            raise ValueError(
                f"{source}.{name}.K: gain matrix must have shape ({H + 1}, {H + 1}) for harmonics 0..{H}; "
                f"found shape {tuple(np.shape(spec['K']))}"
            )
        return Controller(name, gain_scale * arr.astype(complex), str(spec.get("description", "")))
    K = np.zeros((H + 1, H + 1), complex)
    phases = {}
    gains = {}
    for key, val in spec.items():
        if key == "description":
            continue
        m = _KEY.match(str(key))
        if not m:
            raise ValueError(
                f"{source}.{name}: unknown field '{key}'; expected kPQ (gain) or bPQ (phase, deg) with P, Q in 0..{H}"
            )
        kind, p, q = m.group(1), int(m.group(2)), int(m.group(3))
        if p > H or q > H:
            raise ValueError(
                f"{source}.{name}.{key}: harmonic {max(p, q)} exceeds the controller's highest harmonic {H}"
            )
        (gains if kind == "k" else phases)[(p, q)] = float(val)
    for pq in phases:
        if pq not in gains:
            raise ValueError(f"{source}.{name}.b{pq[0]}{pq[1]}: a spatial phase without a gain k{pq[0]}{pq[1]}")
    for (p, q), k in gains.items():
        K[p, q] = gain_scale * k * np.exp(1j * np.deg2rad(phases.get((p, q), 0.0)))
    return Controller(name, K, str(spec.get("description", "")))


def controllers_from_config(
    rig_control: dict,
    extra: dict | None = None,
    *,
    max_harmonic: int = 3,
    rig_source: str = "rig control.controllers",
    extra_source: str = "control.extra_controllers",
) -> dict[str, Controller]:
    """Table 5.1 (the rig file's ``control.controllers``, shared with the simulator) plus extra controllers.

    ``extra`` entries may name a ``base`` controller and override some of its fields (the errata variants:
    HFC with k21 = 2 e^{i135 deg}, DF with beta33 = 90 deg).

    Parameters
    ----------
    rig_control : dict
        The rig file's ``control`` mapping; reads ``controllers`` ({name: Table 5.1 spec, see
        :func:`controller_from_spec`}) and ``gain_scale`` (multiplies every gain; 1 if absent).
    extra : dict or None
        The config's ``control.extra_controllers`` ({name: spec, optionally with ``base``: a rig controller
        whose fields the spec overrides}); None = none.
    max_harmonic : int
        H: every controller is on harmonics 0..H.
    rig_source, extra_source : str
        Where the two mappings come from, for the error messages.

    Returns
    -------
    dict of str to Controller
        The rig file's controllers, then the extra ones (an extra one replaces a rig one of the same name).

    Raises
    ------
    ValueError
        An unknown ``base``, or see :func:`controller_from_spec`.
    """
    scale = float(rig_control.get("gain_scale", 1.0))
    specs = dict(rig_control["controllers"])
    out = {
        name: controller_from_spec(name, spec, gain_scale=scale, max_harmonic=max_harmonic, source=rig_source)
        for name, spec in specs.items()
    }
    for name, spec in (extra or {}).items():
        spec = dict(spec)
        base = spec.pop("base", None)
        if base is not None:
            if base not in specs:
                raise ValueError(f"{extra_source}.{name}.base: unknown controller '{base}'; known: {sorted(specs)}")
            spec = {**specs[base], **spec}
        out[name] = controller_from_spec(name, spec, gain_scale=scale, max_harmonic=max_harmonic, source=extra_source)
    return out


def real_gain(K) -> np.ndarray:
    """Real matrix of a complex-harmonic gain on coefficient vectors ``[f0, c1, s1, ..., cH, sH]``.

    ``gamma_p = K[p, q] phi_q`` with ``phi_q = c_q + i s_q`` (``phi_0`` real, ``gamma_0`` its real part).

    Parameters
    ----------
    K : array_like, complex, shape (H+1, H+1)
        Complex-harmonic gain (AGV rad per flow coefficient).

    Returns
    -------
    ndarray, shape (2H+1, 2H+1)
        The same gain on real coefficient vectors: ``[gamma_0, c_1, s_1, ...] = R @ [phi_0, c_1, s_1, ...]``.
    """
    K = np.asarray(K, dtype=complex)
    H = K.shape[0] - 1
    R = np.zeros((2 * H + 1, 2 * H + 1))
    for p in range(H + 1):
        for q in range(H + 1):
            k = K[p, q]
            if k == 0:
                continue
            if p == 0 and q == 0:
                R[0, 0] = k.real
            elif p == 0:
                R[0, 2 * q - 1], R[0, 2 * q] = k.real, -k.imag
            elif q == 0:
                R[2 * p - 1, 0], R[2 * p, 0] = k.real, k.imag
            else:
                R[2 * p - 1 : 2 * p + 1, 2 * q - 1 : 2 * q + 1] = [[k.real, -k.imag], [k.imag, k.real]]
    return R


def sensor_dft(sensor_angles_deg, max_harmonic: int, *, name: str = "sensors") -> np.ndarray:
    """Real sensor DFT ``F_ns`` (Eq. 5.4): coefficients ``[h0, c1, s1, ...]`` from the sensor readings.

    Parameters
    ----------
    sensor_angles_deg : array_like, shape (n_s,)
        Sensor angles around the annulus (deg); equally spaced.
    max_harmonic : int
        H: harmonics 0..H resolved.
    name : str
        The layout's name, for the error messages.

    Returns
    -------
    ndarray, shape (2H+1, n_s)
        Real harmonic coefficients ``[h0, c1, s1, ..., cH, sH]`` of a vector of the n_s sensor readings.

    Raises
    ------
    ValueError
        Fewer than ``2 H + 1`` sensors, or sensors not equally spaced.
    """
    th = np.deg2rad(np.asarray(sensor_angles_deg, float))
    H = int(max_harmonic)
    if th.size < 2 * H + 1:
        raise ValueError(
            f"layout '{name}': {th.size} sensors cannot resolve harmonics 0..{H}; need at least 2*{H}+1 = {2 * H + 1}"
        )
    gaps = np.diff(np.sort(th % (2 * np.pi)))
    if th.size > 1 and not np.allclose(gaps, 2 * np.pi / th.size, atol=1e-9):
        raise ValueError(
            f"layout '{name}': the sensor DFT (Eq. 5.4) needs equally spaced sensors; "
            f"found gaps {np.rad2deg(gaps).round(3).tolist()} deg"
        )
    W = fourier.harmonics_from_sensors(np.eye(th.size), th, H)  # (n_s, H+1): row j = unit reading at j
    F = np.empty((2 * H + 1, th.size))
    F[0] = W[:, 0].real
    F[1::2] = W[:, 1:].real.T
    F[2::2] = W[:, 1:].imag.T
    return F


def actuator_synthesis(actuator_angles_deg, max_harmonic: int) -> np.ndarray:
    """``F_na^-1`` (Eq. 5.6): vane deflections from the commanded coefficients.

    Parameters
    ----------
    actuator_angles_deg : array_like, shape (n_a,)
        Vane (AGV) angles around the annulus (deg).
    max_harmonic : int
        H: harmonics 0..H commanded.

    Returns
    -------
    ndarray, shape (n_a, 2H+1)
        Deflection of each vane (rad) from the real coefficients ``[gamma_0, c1, s1, ..., cH, sH]`` (rad).
    """
    return fourier.synthesis_matrix(int(max_harmonic), np.deg2rad(np.asarray(actuator_angles_deg, float)))


def k_prime(K, sensor_angles_deg, actuator_angles_deg, *, name: str = "sensors") -> np.ndarray:
    """``K' = F_na^-1 K F_ns`` (Eq. 5.6): sensor readings -> vane deflections.

    Parameters
    ----------
    K : array_like, complex, shape (H+1, H+1)
        Complex-harmonic gain (AGV rad per flow coefficient); H is taken from its shape.
    sensor_angles_deg : array_like, shape (n_s,)
        Sensor angles (deg), equally spaced (:func:`sensor_dft`).
    actuator_angles_deg : array_like, shape (n_a,)
        Vane angles (deg).
    name : str
        The layout's name, for the error messages.

    Returns
    -------
    ndarray, shape (n_a, n_s)
        Vane deflection (rad) per unit flow-coefficient perturbation at each sensor.
    """
    K = np.asarray(K)
    H = K.shape[0] - 1
    return actuator_synthesis(actuator_angles_deg, H) @ real_gain(K) @ sensor_dft(sensor_angles_deg, H, name=name)


def controller_matrices(name: str, rig):
    """Constant-gain controller of Table 5.1 for the rig simulator: ``(K, K')`` for the rig's 16 hot-wires and
    12 vanes (radians per flow coefficient at x_m; see the module docstring for the sign).

    Parameters
    ----------
    name : str, a key of the rig file's ``control.controllers``
    rig : RigConfig (``analysis.rigdata.description``)

    Returns
    -------
    K : ndarray complex (4, 4); Kprime : ndarray (12, 16)
    """
    known = rig["control"]["controllers"]
    if name not in known:
        raise ValueError(
            f"{getattr(rig, 'path', 'rig')}: control.controllers has no controller '{name}'; known: {sorted(known)}"
        )
    c = controller_from_spec(
        name,
        known[name],
        gain_scale=float(rig["control"].get("gain_scale", 1.0)),
        source=f"{getattr(rig, 'path', 'rig')}: control.controllers",
    )
    return c.K, k_prime(c.K, rig.hotwire_angles_deg, rig.vane_angles_deg)


def rotation_matrix(n: int, theta_o_deg: float) -> np.ndarray:
    """Real coefficient map of ``f(theta) -> f(theta + theta_o)`` (harmonics 0..n; shape (2n+1, 2n+1)).

    In complex harmonics ``f_n -> f_n e^{-i n theta_o}``: the flow seen by sensors turned by ``+theta_o``,
    equivalently the flow of the screen turned by ``-theta_o`` (Eq. 5.7 in the Eq. 3.75 convention).
    Orthogonal: its inverse is its transpose.

    Parameters
    ----------
    n : int
        Highest harmonic.
    theta_o_deg : float
        Offset theta_o (deg).

    Returns
    -------
    ndarray, shape (2n+1, 2n+1)
        Acts on real coefficient vectors ``[f0, c1, s1, ..., cn, sn]``.
    """
    a = np.deg2rad(theta_o_deg) * np.arange(1, n + 1)
    P = np.zeros((2 * n + 1, 2 * n + 1))
    P[0, 0] = 1.0
    c, s = np.cos(a), np.sin(a)
    i = np.arange(1, n + 1)
    P[2 * i - 1, 2 * i - 1] = c
    P[2 * i - 1, 2 * i] = s
    P[2 * i, 2 * i - 1] = -s
    P[2 * i, 2 * i] = c
    return P


@dataclass(frozen=True)
class Layout:
    """Where the loop senses and actuates.

    Attributes
    ----------
    name : str
    sensor_angles_deg : ndarray, shape (n_s,)
    actuator_angles_deg : ndarray, shape (n_a,)
    station : {"measurement", "rotor1"}
        ``measurement``: hot-wires at x_m (model output C, Dz); ``rotor1``: behind rotor 1 (dphi^(3)).
    actuator_sector_deg : float
        Width of each vane's sector (piecewise-constant deflection pattern).
    """

    name: str
    sensor_angles_deg: np.ndarray
    actuator_angles_deg: np.ndarray
    station: str = "measurement"
    actuator_sector_deg: float = 30.0
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.station not in STATIONS:
            raise ValueError(
                f"layout '{self.name}'.station: unknown station '{self.station}'; expected one of {STATIONS}"
            )

    def check(self, max_harmonic: int) -> None:
        """Raise ValueError if the sensors or actuators cannot resolve harmonics 0..max_harmonic.

        Parameters
        ----------
        max_harmonic : int
            H: needs at least 2H+1 equally spaced sensors and 2H+1 actuators.
        """
        sensor_dft(self.sensor_angles_deg, max_harmonic, name=self.name)
        if len(self.actuator_angles_deg) < 2 * max_harmonic + 1:
            raise ValueError(
                f"layout '{self.name}': {len(self.actuator_angles_deg)} actuators cannot synthesize "
                f"harmonics 0..{max_harmonic}; need at least {2 * max_harmonic + 1}"
            )


def _ring(spec: dict, where: str) -> np.ndarray:
    try:
        count, first, spacing = int(spec["count"]), float(spec["first_angle_deg"]), spec.get("spacing_deg")
    except KeyError as exc:
        raise ValueError(f"{where}: missing field {exc}") from None
    spacing = 360.0 / count if spacing is None else float(spacing)
    return (first + spacing * np.arange(count)) % 360.0


def layouts_from_config(cfg: dict, rig, *, source: str = "control.layouts") -> dict[str, Layout]:
    """Layouts from the ``control.layouts`` config section.

    Each entry: ``sensors: rig`` (the rig's 16 hot-wires) or ``{count, first_angle_deg, spacing_deg}``;
    ``actuators: rig`` (the 12 AGVs) or the same ring form; ``station: measurement | rotor1``.

    Parameters
    ----------
    cfg : dict
        The validated ``control.layouts`` section ({name: entry}); reads each entry's ``sensors``,
        ``actuators`` (default ``rig``), ``station`` and ``label`` (default: the name), and of a ring
        ``count``, ``first_angle_deg`` (deg, default 0) and ``spacing_deg`` (deg, default 360/count).
    rig : RigConfig
        The rig description: ``hotwire_angles_deg``, ``vane_angles_deg`` and ``agvs.spacing_deg`` (deg).
    source : str
        Where ``cfg`` comes from, for the error messages.

    Returns
    -------
    dict of str to Layout
        One layout per entry; a ring of vanes has sectors of 360/count deg, the rig's vanes the rig's spacing.
    """
    out = {}
    for name, spec in cfg.items():
        s, a = spec["sensors"], spec["actuators"]  # defaults: control.schema.yaml
        sens = np.asarray(rig.hotwire_angles_deg) if s == "rig" else _ring(s, f"{source}.{name}.sensors")
        act = np.asarray(rig.vane_angles_deg) if a == "rig" else _ring(a, f"{source}.{name}.actuators")
        sector = float(rig["agvs"]["spacing_deg"]) if a == "rig" else 360.0 / act.size
        out[name] = Layout(name, sens, act, str(spec["station"]), sector, {"label": spec.get("label", name)})
    return out
