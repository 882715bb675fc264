"""`snakemake --lint` is clean and the parse step stays cheap on the default (thesis) configuration."""

import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")


def test_snakemake_lint_is_clean():
    r = subprocess.run([str(SNAKEMAKE), "--lint"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "Lints for" not in r.stdout + r.stderr


def test_default_dry_run_parses_quickly():
    t0 = time.perf_counter()
    r = subprocess.run(
        [str(SNAKEMAKE), "-n", "-j2", "--quiet", "rules"], cwd=ROOT, capture_output=True, text=True, timeout=300
    )
    elapsed = time.perf_counter() - t0
    assert r.returncode == 0, r.stderr[-3000:]
    # parse + DAG of the full thesis campaign (hundreds of jobs) without reading any data file
    assert elapsed < 60, elapsed


def test_duplicate_keys_in_a_config_file_are_refused(tmp_path):
    """Snakemake's YAML reader would keep the last of two equal keys silently; the workflow refuses them."""
    cfg = tmp_path / "extra.yaml"
    cfg.write_text("processing:\n  n_harmonics: 3\nprocessing:\n  n_harmonics: 2\n")
    r = subprocess.run(
        [str(SNAKEMAKE), "-n", "-j1", "--quiet", "rules", "--configfile", "config/config.yaml", str(cfg)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode != 0
    assert f"{cfg}: line 3: duplicate key 'processing' (first at line 1)" in r.stdout + r.stderr
