"""CPU seconds of the recovery page's figures (processing.recovery), drawn from a recovery.json.

Usage: ``python benchmarks/bench_P2_recovery_page.py <recovery.json> [repeats]`` — warm (imports and a first
drawing paid once), then process CPU time (user + sys) per figure and for the whole page.
"""

import json
import sys
import tempfile
import time
from pathlib import Path

from analysis.processing import recovery as rec


def main(path: str, repeats: int = 1) -> None:
    res = json.loads(Path(path).read_text())
    rec._kings_figure(res)  # warm: matplotlib, fonts
    for name, draw in (
        ("kings", rec._kings_figure),
        ("tf", rec._tf_points_figure),
        ("closed_loop", rec._closed_loop_figure),
        ("mimo", rec._mimo_figure),
    ):
        t0 = time.process_time()
        for _ in range(repeats):
            draw(res)
        print(f"{name:12s} {(time.process_time() - t0) / repeats:7.2f} s CPU")
    t0 = time.process_time()
    with tempfile.TemporaryDirectory() as d:
        rec.render_recovery_page(res, Path(d) / "recovery.html")
    print(f"{'page':12s} {time.process_time() - t0:7.2f} s CPU")


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 1)
