"""Benchmark of the stallscope rational fitter against scipy's AAA and scikit-rf's VectorFitting.

Run: ``.venv/bin/python benchmarks/bench_sysid.py`` (a plain script; about a minute on 2 cores).
Writes a Markdown table to stdout and to ``benchmarks/results/bench_sysid.md`` (git-ignored).

Every method sees the same data set in one run; time is the best of ``REPEAT`` runs (wall clock). The
repeats are interleaved (each round runs every method once), so a burst of background load on the shared
machine affects all methods of a data set alike instead of one method's block of repeats.
Accuracy measures:
* ``pole err``: max relative error of the poles after optimal matching to the true ones (blank if the
  method returned a different number of poles);
* ``fit err``: RMS error on the fitted points relative to RMS |g|;
* ``val err``: the same on a validation grid between the fitted points, against the noiseless truth
  (for noisy data this is the error that matters).
The ratio columns divide by stallscope's value on the same row set (ratios > 1: stallscope is better
or faster).

Notes on fairness: AAA is scalar (each output fitted separately, not a common denominator) and picks
its own degree; it is run with ``max_terms = order + 1`` (degree <= order) and ``rtol`` at round-off.
scikit-rf's VectorFitting fits real (conjugate-symmetric) systems only, so it is skipped on the
complex-harmonic data sets; it is given the true numbers of real and complex poles, log initial
spacing, 2-output data as a 2-port with S11 = g1, S21 = S12 = g2, S22 = g1 (common poles).
scikit-rf is not a stallscope dependency: install it with ``pip install scikit-rf`` to include it.
"""

from __future__ import annotations

import os

# One BLAS thread for every method: the matrices are small, and on a shared 2-core machine threaded BLAS
# adds large, random overheads that would swamp the comparison.
for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import sys
import time
import warnings
from pathlib import Path

import numpy as np
from scipy.interpolate import AAA
from scipy.optimize import linear_sum_assignment

from analysis.sysid import fit_frd
from analysis.sysid.synthetic import log_frequencies, random_system

REPEAT = 7
OUT = Path(__file__).resolve().parent / "results" / "bench_sysid.md"

try:
    import skrf
    from skrf.vectorFitting import VectorFitting
except ImportError:  # pragma: no cover
    skrf = None


def pole_error(true, found):
    if found is None or len(found) != len(true):
        return np.nan
    C = np.abs(true[:, None] - found[None, :]) / np.abs(true[:, None])
    r, c = linear_sum_assignment(C)
    return float(C[r, c].max())


def rel_rms(ghat, g):
    return float(np.sqrt(np.sum(np.abs(ghat - g) ** 2) / np.sum(np.abs(g) ** 2)))


def timed_interleaved(fns):
    """Best-of-``REPEAT`` wall-clock time and last output of each callable in ``fns`` (dict), round-robin."""
    best = {k: np.inf for k in fns}
    out = {}
    for _ in range(REPEAT):
        for k, fn in fns.items():
            t = time.perf_counter()
            out[k] = fn()
            best[k] = min(best[k], time.perf_counter() - t)
    return {k: (best[k], out[k]) for k in fns}


def datasets():
    """(name, truth model, omega, data, std or None, real, order, n_real_poles)."""
    sets = []
    rng = np.random.default_rng(2024)
    m = random_system(rng, 20, 1, 1, decades=5, f_min=1e-2, real=True, n_real_poles=2)
    w = log_frequencies(3e-3, 3e3, 400)
    sets.append(("real SISO n=20, 5 decades, noiseless", m, w, m.frequency_response(w), None, True, 20, 2))
    m = random_system(rng, 20, 2, 1, decades=5, f_min=1e-2, real=True, n_real_poles=2)
    sets.append(("real 2-output n=20, 5 decades, noiseless", m, w, m.frequency_response(w), None, True, 20, 2))
    m = random_system(rng, 20, 1, 1, decades=5, f_min=1e-2)
    w2 = log_frequencies(3e-3, 3e3, 300, two_sided=True)
    sets.append(("complex SISO n=20, 5 decades, noiseless", m, w2, m.frequency_response(w2), None, False, 20, 0))
    m = random_system(rng, 8, 1, 1, decades=2, f_min=0.1, real=True)
    w3 = log_frequencies(0.03, 30, 200)
    g0 = m.frequency_response(w3)
    sd = 0.01 * np.abs(g0)
    g = g0 + sd * (rng.standard_normal(g0.shape) + 1j * rng.standard_normal(g0.shape)) / np.sqrt(2)
    sets.append(("real SISO n=8, 1 % noise", m, w3, g, sd, True, 8, 0))
    m = random_system(rng, 8, 1, 1, decades=2, f_min=0.1)
    w4 = log_frequencies(0.03, 30, 150, two_sided=True)
    g0 = m.frequency_response(w4)
    sd = 0.01 * np.abs(g0)
    g = g0 + sd * (rng.standard_normal(g0.shape) + 1j * rng.standard_normal(g0.shape)) / np.sqrt(2)
    sets.append(("complex SISO n=8, 1 % noise", m, w4, g, sd, False, 8, 0))
    return sets


def validation_grid(w):
    if np.all(w > 0):
        lw = np.log(w)
        return np.exp(0.5 * (lw[1:] + lw[:-1]))
    return 0.5 * (w[1:] + w[:-1])


def run_ours(w, g, sd, real, order):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = fit_frd(w, g, order, std=sd, real=real)
    return res.model.poles, (lambda ww: res.model.frequency_response(ww))


def run_aaa(w, g, sd, real, order):
    z = 1j * w
    n_out = g.shape[0]
    fits = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for o in range(n_out):
            if real:  # give AAA the conjugate-symmetric data too (it cannot impose the symmetry)
                zz = np.concatenate([np.conj(z[::-1]), z])
                yy = np.concatenate([np.conj(g[o, 0][::-1]), g[o, 0]])
            else:
                zz, yy = z, g[o, 0]
            fits.append(AAA(zz, yy, rtol=1e-15, max_terms=order + 1))
    poles = fits[0].poles() if n_out == 1 else None

    def ev(ww):
        return np.stack([f(1j * ww) for f in fits])[:, None, :]

    return poles, ev


def run_vf(w, g, sd, real, order, n_real):
    if skrf is None or not real:
        return None
    f_hz = w / (2 * np.pi)
    n_out = g.shape[0]
    if n_out == 1:
        s = g[0, 0][:, None, None]
    else:
        s = np.empty((w.size, 2, 2), complex)
        s[:, 0, 0] = s[:, 1, 1] = g[0, 0]
        s[:, 1, 0] = s[:, 0, 1] = g[1, 0]
    freq = skrf.Frequency.from_f(f_hz, unit="hz")
    ntw = skrf.Network(frequency=freq, s=s)
    vf = VectorFitting(ntw)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import logging

        logging.getLogger("skrf").setLevel(logging.ERROR)
        vf.vector_fit(
            n_poles_real=n_real,
            n_poles_cmplx=(order - n_real) // 2,
            init_pole_spacing="log",
            parameter_type="s",
            fit_constant=True,
            fit_proportional=False,
            enforce_dc=False,
        )
    p = vf.poles
    poles = np.concatenate([p[p.imag == 0].real.astype(complex), p[p.imag != 0], np.conj(p[p.imag != 0])])

    def ev(ww):
        fh = ww / (2 * np.pi)
        out = np.empty((n_out, 1, ww.size), complex)
        out[0, 0] = vf.get_model_response(0, 0, freqs=fh)
        if n_out == 2:
            out[1, 0] = vf.get_model_response(1, 0, freqs=fh)
        return out

    return poles, ev


def main():
    rows = []
    for name, m, w, g, sd, real, order, n_real in datasets():
        wv = validation_grid(w)
        gv = m.frequency_response(wv)
        g0 = m.frequency_response(w)
        fns = {
            "stallscope fit_frd": lambda: run_ours(w, g, sd, real, order),
            "scipy AAA": lambda: run_aaa(w, g, sd, real, order),
        }
        if skrf is not None and real:
            fns["scikit-rf VectorFitting"] = lambda: run_vf(w, g, sd, real, order, n_real)
        results = {k: (t, *out) for k, (t, out) in timed_interleaved(fns).items()}
        if skrf is None:
            results["scikit-rf VectorFitting"] = None
        ours = None
        for meth, r in results.items():
            if r is None:
                rows.append([name, meth, "skipped (scikit-rf not installed)", "", "", "", "", "", ""])
                continue
            t, p, ev = r
            pe = pole_error(m.poles, p)
            fe = rel_rms(ev(w), g)
            ve = rel_rms(ev(wv), gv)
            if ours is None:
                ours = (t, pe, ve)
            rows.append(
                [
                    name,
                    meth,
                    f"{pe:.1e}" if np.isfinite(pe) else "n/a",
                    f"{fe:.1e}",
                    f"{ve:.1e}",
                    f"{t * 1e3:.1f}",
                    f"{(ve / ours[2]):.2g}" if ours[2] > 0 else "",
                    f"{(t / ours[0]):.2g}",
                    "" if meth != "stallscope fit_frd" else f"truth-level: {rel_rms(g0, g):.1e}",
                ]
            )
        if not real:
            rows.append(
                [name, "scikit-rf VectorFitting", "n/a: complex (non-conjugate-symmetric) data", "", "", "", "", "", ""]
            )
    head = [
        "data set",
        "method",
        "pole err",
        "fit err",
        "val err (vs truth)",
        "time [ms]",
        "val err / ours",
        "time / ours",
        "note",
    ]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    import platform

    import scipy

    ver = f"numpy {np.__version__}, scipy {scipy.__version__}" + (f", scikit-rf {skrf.__version__}" if skrf else "")
    text = (
        f"# stallscope sysid benchmark\n\n{platform.processor() or platform.machine()}, {ver}; best of {REPEAT} runs, one BLAS thread.\n"
        "'truth-level' = RMS of the noise itself relative to |g| (the fit err a perfect model gets).\n\n"
        + "\n".join(lines)
        + "\n"
    )
    print(text)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
