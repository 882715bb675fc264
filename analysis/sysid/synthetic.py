"""Seeded random test systems with known poles and residues (for tests and benchmarks)."""

from __future__ import annotations

import numpy as np

from analysis.sysid.model import RationalModel


# shape: eleven parameters - the size of the test system (order, outputs, inputs) and the keyword-only knobs of
# its pole/residue distribution, each with a default; tests set one or two, a settings object would only rename them.
def random_system(
    rng: np.random.Generator,
    order: int,
    n_out: int = 1,
    n_in: int = 1,
    *,
    decades: float = 5.0,
    f_min: float = 1e-2,
    damping: tuple[float, float] = (0.02, 0.3),
    real: bool = False,
    n_real_poles: int = 0,
    proper: bool = True,
    unstable_pairs: int = 0,
) -> RationalModel:
    """Random stable (optionally partly unstable) common-denominator system with known poles/residues.

    Pole magnitudes are log-uniform over ``[f_min, f_min * 10**decades]`` rotor frequencies (the
    extremes are always included, so the poles span exactly ``decades`` decades); damping ratios are
    uniform in ``damping``. Complex systems (``real=False``) draw unpaired poles with frequencies of
    either sign, as complex-harmonic transfer functions do (Eq. 3.75); real systems use conjugate pairs
    and ``n_real_poles`` real poles. ``unstable_pairs`` flips the sign of the real part of that many
    poles (pairs for real systems).

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of the random draws (seeded by the caller).
    order : int
        Number of poles.
    n_out, n_in : int
        Outputs and inputs of the residue matrices.
    decades : float
        Decades spanned by the pole magnitudes.
    f_min : float
        Smallest pole magnitude, rotor frequencies.
    damping : tuple of float
        Range ``(low, high)`` of the damping ratios (dimensionless).
    real : bool
        A real system (conjugate pairs, real residues of the real poles, real feedthrough).
    n_real_poles : int
        Real poles of a real system (``order - n_real_poles`` must be even).
    proper : bool
        With a random feedthrough (else zero).
    unstable_pairs : int
        Poles (pairs for real systems) mirrored into the right half plane: for a complex system the poles
        from the median magnitude upwards, for a real one the pairs of smallest magnitude.

    Returns
    -------
    RationalModel
        With ``poles`` (order,), ``residues`` (order, n_out, n_in) and ``feedthrough`` (n_out, n_in).
    """
    m_shape = (n_out, n_in)
    if real:
        n_pairs = (order - n_real_poles) // 2
        if 2 * n_pairs + n_real_poles != order:
            raise ValueError(
                f"order: expected order - n_real_poles even for a real system, got {order} and {n_real_poles}"
            )
        k = n_pairs + n_real_poles
    else:
        k = order
    mags = f_min * 10 ** (decades * np.sort(rng.uniform(0, 1, k)))
    mags[0], mags[-1] = f_min, f_min * 10**decades
    rng.shuffle(mags)
    zeta = rng.uniform(*damping, k)
    poles, residues = [], []

    def resid():
        return rng.standard_normal(m_shape) + 1j * rng.standard_normal(m_shape)

    if real:
        for i in range(n_pairs):
            p = mags[i] * (-zeta[i] + 1j * np.sqrt(1 - zeta[i] ** 2))
            r = resid() * mags[i]
            poles += [p, np.conj(p)]
            residues += [r, np.conj(r)]
        for i in range(n_pairs, k):
            poles.append(-mags[i] + 0j)
            residues.append(rng.standard_normal(m_shape) * mags[i] + 0j)
    else:
        sign = rng.choice([-1.0, 1.0], k)
        for i in range(k):
            poles.append(mags[i] * (-zeta[i] + 1j * sign[i] * np.sqrt(1 - zeta[i] ** 2)))
            residues.append(resid() * mags[i])
    poles = np.array(poles)
    residues = np.array(residues)
    if unstable_pairs:
        idx = np.argsort(np.abs(poles))
        if real:
            cand = [j for j in idx if poles[j].imag > 0][:unstable_pairs]
            for j in cand:
                kk = int(np.argmin(np.abs(poles - np.conj(poles[j]))))
                poles[j] = -np.conj(poles[j])
                poles[kk] = np.conj(poles[j])
        else:
            for j in idx[len(idx) // 2 : len(idx) // 2 + unstable_pairs]:
                poles[j] = -np.conj(poles[j])
    D = (
        (rng.standard_normal(m_shape) + (0 if real else 1j) * rng.standard_normal(m_shape))
        if proper
        else np.zeros(m_shape)
    )
    return RationalModel(poles, residues, D)


def log_frequencies(f_min: float, f_max: float, n: int, *, two_sided: bool = False) -> np.ndarray:
    """Log-spaced frequencies; with ``two_sided`` also their negatives (strictly increasing).

    Parameters
    ----------
    f_min, f_max : float
        Smallest and largest frequency, rotor frequencies (positive).
    n : int
        Number of frequencies per sign.
    two_sided : bool
        Prepend the negatives (counter-rotating side of a complex-harmonic transfer function).

    Returns
    -------
    ndarray, shape (n,) or (2 n,)
        The frequencies, rotor frequencies, strictly increasing.
    """
    w = np.geomspace(f_min, f_max, n)
    return np.concatenate([-w[::-1], w]) if two_sided else w
