"""Benchmark of the run report's figures alone (issue 11, slice R2): warm CPU ms of the time-trace section and of
the PSD section of one page, per run, on the products of a finished ``ci`` workflow folder.

Times ``_traces_section(processed_run)`` and ``_psd_section(spectrum_path, run_id)`` of
:mod:`analysis.processing.run_report` (the two figure sections of a page; their signatures are those of the
matplotlib version too, so ``--tree`` can point at an older checkout to compare), after one warm-up call each
(imports, caches), with ``time.process_time``; prints ms per section and the size of what the page embeds.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_R2_quicklook.py [root] [--tree DIR] [--runs a,b]
[--repeat 10]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
RUNS = "forced_d19_p7.0_h1_w0.2000,stall_d19,noise_d19_p1.0,closedloop_d19_DF_m0.4"


def _warm_ms(call, repeat: int) -> tuple[float, object]:
    """Warm CPU ms of ``call()`` (one warm-up call, then the mean of ``repeat``) and its last result."""
    out = call()
    t0 = time.process_time()
    for _ in range(repeat):
        out = call()
    return 1e3 * (time.process_time() - t0) / repeat, out


def _embedded_kib(section: dict) -> float:
    """KiB of the figure a section embeds (inline SVG or PNG data URI)."""
    return len(section.get("svg") or section.get("uri") or "") / 1024


def main(argv=None) -> None:
    """Print the warm CPU ms of each figure section of the chosen runs' pages.

    Parameters
    ----------
    argv : sequence of str or None
        The options of the module docstring (None: the command line).
    """
    options = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    options.add_argument("root", nargs="?", default=str(REPO))  # a checkout (or copy) where the ci workflow ran
    options.add_argument("--tree", default=str(REPO))
    options.add_argument("--runs", default=RUNS)
    options.add_argument("--repeat", type=int, default=10)
    args = options.parse_args(argv)
    sys.path.insert(0, args.tree)
    from analysis.processing import run_report as rr
    from analysis.processing.pipeline import read_processed

    out = Path(args.root) / "data" / "processed" / "ci"
    print(f"code of {rr.__file__}")
    for run_id in args.runs.split(","):
        p = read_processed(out / "runs" / f"{run_id}.h5")
        ms, section = _warm_ms(lambda: rr._traces_section(p), args.repeat)
        line = f"{run_id:28s} traces {ms:7.1f} ms {_embedded_kib(section):6.1f} KiB"
        spectrum = out / "spectra" / f"{run_id}.npz"
        if spectrum.exists():
            ms, section = _warm_ms(lambda: rr._psd_section(spectrum, run_id), args.repeat)
            line += f"   psd {ms:7.1f} ms {_embedded_kib(section):6.1f} KiB"
        print(line, flush=True)


if __name__ == "__main__":
    main()
