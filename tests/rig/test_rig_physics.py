"""The generated ``ci`` campaign against the MODEL (never against the simulator's internal arrays).

Every test reads the raw files with the public readers; the ground truth supplies only what a perfect
analysis would know (true King's-law coefficients, model matrices and eigenvalues, the AGV clock).
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis import fourier
from analysis.rig.dynamics import ModalPlant
from analysis.rigdata.formats import read_scanivalve
from analysis.rigdata.description import bessel_response

from truthtools import flow_from_hotwire, harmonics, kings_from_truth, load_run, two_sided_psd

pytestmark = pytest.mark.slow
F_ROTOR = 40.0  # Hz, 2400 rpm
FS = 500.0


def _psd_harmonics(ci, run_id, nperseg=2000):
    man, tr, hw, _ = load_run(ci.raw, ci.truth, run_id)
    H = harmonics(flow_from_hotwire(hw, tr), hw)
    out = []
    for n in range(4):
        f, P = two_sided_psd(H[:, n], FS, nperseg)
        out.append((f / F_ROTOR, P))
    return tr, out


@pytest.mark.parametrize("run_id", ["noise_d19_p1.0", "noise_uniform_p1.0"])
def test_first_harmonic_psd_peaks_at_model_first_mode(ci_campaign, run_id):
    tr, psds = _psd_harmonics(ci_campaign, run_id)
    w, P = psds[1]
    band = (w > 0.1) & (w < 0.9)
    peak = w[band][np.argmax(P[band])]
    model = float(tr["model"]["first_mode_frequency"])
    assert abs(peak - model) <= 0.02, f"PSD peak at {peak:.4f} omega_r, model first mode {model:.4f}"
    # co-rotating: the peak is at positive frequency, the negative side is much lower
    neg = (w < -0.1) & (w > -0.9)
    assert P[band].max() > 5 * P[neg].max()


def _local_ratio(w, P, w0, half=0.012, ring=(0.03, 0.08)):
    """Peak PSD within ``half`` of w0 over the median of the surrounding ring."""
    d = np.abs(w - w0)
    peak = P[d <= half].max()
    floor = np.median(P[(d > ring[0]) & (d < ring[1])])
    return peak / floor


def test_once_per_rev_peak_and_sidebands(ci_campaign):
    tr, psds = _psd_harmonics(ci_campaign, "noise_d19_p1.0", nperseg=4000)
    w1 = float(tr["model"]["first_mode_frequency"])
    for n in range(4):
        w, P = psds[n]
        assert _local_ratio(w, P, 1.0) > 30, f"harmonic {n}: no strong peak at exactly 1 omega_r"
    # sidebands omega_r - omega_1 and omega_r + omega_1 (modulation of the first mode, §4.2.2)
    lower = max(_local_ratio(*psds[n], 1.0 - w1) for n in range(4))
    upper = max(_local_ratio(*psds[n], 1.0 + w1) for n in range(4))
    assert lower > 3 and upper > 3, f"sideband/floor ratios: lower {lower:.2f}, upper {upper:.2f}"


def _correlate(x, t, f_hz):
    """Complex amplitude of the e^{+i 2 pi f t} component (whole periods): (1/T) sum x e^{-i 2 pi f t}.

    ``f_hz < 0`` picks the counter-rotating component of a complex harmonic c + i s (Eq. 3.75).
    """
    return (x * np.exp(-2j * np.pi * f_hz * t)[:, None]).mean(axis=0)


def _forced_check(ci, run_id):
    """Measured output harmonics vs the model driven by the measured vane deflections."""
    man, tr, hw, agv = load_run(ci.raw, ci.truth, run_id)
    row = man["run"]
    sign = -1.0 if row["excitation_direction"] == "counter" else 1.0
    f_hz = sign * row["excitation_frequency"] * F_ROTOR
    t = hw.time - hw.time[0]
    flow = flow_from_hotwire(hw, tr)
    m = fourier.n_coefficients(3)
    # real harmonic coefficients of the measured flow (16 sensors) and their e^{-i w t} components
    S = fourier.synthesis_matrix(3, np.deg2rad(hw.sensor_angles_deg))
    coeffs = (flow - flow.mean(axis=0)) @ np.linalg.pinv(S).T
    Y = _correlate(coeffs, t, f_hz)
    # noise level: the same correlation at neighbouring whole-period frequencies
    T = t[-1] + t[1]
    near = [f_hz + k / T * s for k in range(3, 9) for s in (-1, 1)]
    noise = np.array([_correlate(coeffs, t, f) for f in near])
    sigma = np.sqrt(np.mean(np.abs(noise) ** 2, axis=0))
    # vane deflections on the DAQ clock (true controller clock offset and drift from the truth tree)
    off, drift = float(tr["instruments"]["agv_clock_offset"]), float(tr["instruments"]["agv_clock_drift"])
    t_daq = (agv.time - off) / (1 + drift) - hw.time[0]
    sel = (t_daq >= 0) & (t_daq < T)
    U = _correlate(np.deg2rad(agv.deflection_deg[sel]), t_daq[sel], f_hz)
    # model: real-coefficient response C (iw - A)^-1 Bz + Dz, vanes -> coefficients, anti-alias filter
    plant = ModalPlant(tr["model"]["A"], tr["model"]["Bz"], tr["model"]["C"], tr["model"]["Dz"], 1.0)
    w_rotor = f_hz / F_ROTOR
    G = plant.transfer_function([w_rotor], outputs=np.arange(m))[:, :, 0]
    Y_model = bessel_response(f_hz) * (G @ tr["instruments"]["vane_coefficient_matrix"] @ U)
    return row, tr, Y, Y_model, sigma, U


@pytest.mark.parametrize(
    "run_id", ["forced_d19_p7.0_h1_w0.4000", "forced_d19_p7.0_h1_w1.2000", "forced_d19_m0.4_h1_w0.4000_DF"]
)
def test_forced_response_matches_model(ci_campaign, run_id):
    row, tr, Y, Y_model, sigma, _ = _forced_check(ci_campaign, run_id)
    err = np.abs(Y - Y_model)
    strong = np.abs(Y_model) > 5 * sigma
    assert strong[1:3].all(), "the excited harmonic's coefficients must be measurable"
    tol = 4 * sigma + 0.04 * np.abs(Y_model)
    assert np.all(err <= tol), f"|Y - Y_model| = {err}, tolerance {tol}"


def test_forced_correlated_response_over_amplitude_is_model_gain(ci_campaign):
    """Open loop: correlated response / excitation amplitude = |g_pq(i omega)| (App. C.2, Eq. C.11)."""
    row, tr, Y, _, sigma, U = _forced_check(ci_campaign, "forced_d19_p7.0_h1_w0.4000")
    q = int(row["excitation_harmonic"])
    # measured complex input harmonic q of the piecewise-constant vane pattern (12 vanes -> continuous)
    u = np.asarray(tr["instruments"]["vane_coefficient_matrix"]) @ U
    u_q = u[2 * q - 1] + 1j * u[2 * q]
    g = np.asarray(tr["excitation"]["g_pq"])[:, q]
    for p in range(4):
        y_p = Y[0] if p == 0 else Y[2 * p - 1] + 1j * Y[2 * p]
        s_p = sigma[0] if p == 0 else np.hypot(sigma[2 * p - 1], sigma[2 * p])
        meas = abs(y_p / u_q / bessel_response(-row["excitation_frequency"] * F_ROTOR))
        err = 3 * s_p / abs(u_q) + 0.05 * abs(g[p])  # statistical error (C.13) + discrete-vane aliasing
        assert abs(meas - abs(g[p])) <= err, f"p={p}: |g| measured {meas:.4g}, model {abs(g[p]):.4g} +- {err:.2g}"


def test_closed_loop_truth_is_stable(ci_campaign):
    """The DF runs at the -0.4 % point (open-loop unstable) are closed-loop stable. The closed-loop stall run's
    operating point moves along its ramp; its stall flow is checked in tests/rig/test_rig_control.py."""
    runs = [r for r in ci_campaign.runs(controller="DF") if r not in ci_campaign.runs("stall")]
    assert runs
    for run_id in runs:
        tr = load_run(ci_campaign.raw, ci_campaign.truth, run_id)[1]
        assert tr["controller"]["closed_loop_max_abs_z"] < 1.0
        assert tr["model"]["least_stable_eigenvalue"].real > 0, "the -0.4 % point is open-loop unstable"


def test_kings_law_truth_reproduces_pitot_velocities(ci_campaign):
    """§2.4.1: every hot-wire record is aligned with a Pitot reading of the same point of the profile."""
    errors = []
    for run_id in ci_campaign.runs("calibration"):
        man, tr, _, _ = load_run(ci_campaign.raw, ci_campaign.truth, run_id)
        from analysis.rigdata.formats import read_hotwire_log

        kings = kings_from_truth(tr)
        pitot = []
        for entry in man["files"]:
            if entry["instrument"] == "scanivalve":
                scan = read_scanivalve(ci_campaign.raw / run_id / entry["file"])
                tab = scan.table.set_index("channel")["pressure_Pa"]
                for j in range(8):
                    q = tab[f"pitot_total_{j + 1:02d}"] - tab[f"pitot_static_{j + 1:02d}"]
                    angle = (5.0 + 45.0 * j) - scan.screen_angle_deg
                    pitot.append((angle % 360.0, np.sqrt(2 * max(q, 0.0) / scan.air_density)))
        pitot_angles = np.array([p[0] for p in pitot])
        for entry in man["files"]:
            if entry["instrument"] != "hotwire":
                continue
            hw = read_hotwire_log(ci_campaign.raw / run_id / entry["file"])
            u = kings.velocity(hw.voltages.mean(axis=0), float(tr["conditions"]["ambient_temperature"]))
            for w in range(16):
                rel = (hw.sensor_angles_deg[w] - hw.screen_angle_deg) % 360.0
                k = np.flatnonzero(np.abs((pitot_angles - rel + 180) % 360 - 180) < 1e-6)
                assert k.size, f"{entry['file']} wire {w}: no aligned Pitot reading (procedure of §2.4.1)"
                errors.append(u[w] / pitot[k[0]][1] - 1)
    errors = np.array(errors)
    assert errors.size == 3 * 8 * 16  # 3 flows x 8 records x 16 wires: 24 points per wire
    assert np.sqrt(np.mean(errors**2)) < 0.01 and np.abs(errors).max() < 0.03, (
        np.abs(errors).max(),
        np.sqrt(np.mean(errors**2)),
    )


def test_stall_inception_within_one_percent_of_model_stall_point(ci_campaign):
    man, tr, hw, _ = load_run(ci_campaign.raw, ci_campaign.truth, "stall_d19")
    flow = flow_from_hotwire(hw, tr)
    H = harmonics(flow, hw)
    t = hw.time - hw.time[0]
    amp = np.convolve(np.abs(H[:, 1]), np.ones(50) / 50, mode="same")  # 0.1 s running mean
    k = int(np.argmax(amp > 0.08))
    assert amp[k] > 0.08, "no rotating stall cell formed"
    pre = (t > t[k] - 1.0) & (t < t[k] - 0.3)
    measured = flow[pre].mean()
    # 16 sensors alias harmonic 16 of the steady profile into the mean: remove that (known) bias
    grid, at_wires = tr["stall"]["grid_mean_flow"], tr["stall"]["grid_flow_at_hotwires"]
    bias = np.interp(measured, (at_wires.mean(axis=1) - 0)[::-1], (at_wires.mean(axis=1) - grid)[::-1])
    phi_stall = float(tr["stall"]["model_stall_point"])
    assert abs((measured - bias) / phi_stall - 1) < 0.01, f"stalled at {measured - bias:.4f}, model {phi_stall:.4f}"
    # after stall the flow at some sensors collapses (a stall cell, not a small perturbation)
    assert flow[t > t[k] + 0.5].min() < 0.2


def test_closed_loop_attenuates_the_first_mode(ci_campaign):
    """DF control at phi_stall - 0.4 % (open-loop unstable): the first-mode peak of the first harmonic is
    lower than the open-loop peak at phi_stall + 1 % (thesis Fig. 5.3)."""
    _, open_loop = _psd_harmonics(ci_campaign, "noise_d19_p1.0", nperseg=1000)
    tr, closed = _psd_harmonics(ci_campaign, "closedloop_d19_DF_m0.4", nperseg=1000)
    band = lambda w: (w > 0.2) & (w < 0.7)  # noqa: E731
    w, P = open_loop[1]
    wc, Pc = closed[1]
    assert P[band(w)].max() > 3 * Pc[band(wc)].max()
    assert tr["model"]["least_stable_eigenvalue"].real > 0 and tr["controller"]["closed_loop_max_abs_z"] < 1
