"""A workflow job keeps the memory it frees (slice S5 of issue 11, ``analysis.jobs.keep_freed_memory``: glibc's
``mallopt``): the numbers of a chain like a run's (noise by FFT, modal filters, products, the anti-alias filters)
computed in a fresh interpreter with it equal, bit for bit, those computed without it (the plain reference)."""

from __future__ import annotations

import subprocess
import sys

CHAIN = """
import sys, numpy as np, scipy.fft, scipy.signal
if sys.argv[1] == "keep":
    from analysis.jobs import keep_freed_memory
    keep_freed_memory()
out = []
for seed in range(4):  # arrays of megabytes, allocated and freed in turn
    rng = np.random.default_rng(seed)
    x = scipy.fft.irfft(scipy.fft.rfft(rng.standard_normal((34, 14100)), n=14400) / 3.0, n=14400)[:, :14100]
    y = scipy.signal.lfilter([0.2, 0.1], [1.0, -0.9], (rng.standard_normal((51, 34)) @ x), axis=1)
    z = scipy.signal.sosfilt(scipy.signal.bessel(4, 0.2, output="sos"), y.T @ rng.standard_normal((51, 16)), axis=0)
    out.append(z[::7].tobytes())
sys.stdout.buffer.write(b"".join(out))
"""


def _chain(mode: str) -> bytes:
    run = subprocess.run([sys.executable, "-c", CHAIN, mode], capture_output=True, check=True)
    return run.stdout


def test_kept_memory_changes_no_number():
    kept, plain = _chain("keep"), _chain("plain")
    assert len(plain) > 10**6
    assert kept == plain
