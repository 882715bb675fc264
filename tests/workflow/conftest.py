"""One scratch copy of the checkout per test session for the workflow tests (``scratch_checkout``).

The ``ci`` simulated campaign (``ci_run``, then its ``snakemake --report`` archive ``ci_report_zip``) runs first in
it, the recorded campaigns (test_recorded_campaign.py, whose fixture depends on both) after it in the same folder: the model-stage products do not depend on the
campaign, so the second workflow reuses them (Snakemake's own up-to-date checks decide) and only the
campaign's stages run again.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from scratch import copy_checkout, run_snakemake


@pytest.fixture(scope="session")
def scratch_checkout(tmp_path_factory) -> Path:
    work = tmp_path_factory.mktemp("workflow")
    copy_checkout(work)
    return work


@pytest.fixture(scope="session")
def ci_run(scratch_checkout):
    """The whole ``ci`` workflow (``snakemake -j2``) in the scratch checkout: ``(folder, CompletedProcess)``."""
    proc = run_snakemake(scratch_checkout, "-j2", "--config", "campaign={kind: simulated, name: ci}")
    return scratch_checkout, proc


@pytest.fixture(scope="session")
def ci_report_zip(ci_run):
    """``snakemake --report report.zip`` of the finished ``ci`` workflow: ``(zip path, CompletedProcess, reports)``.

    Made before the recorded campaigns run in the same folder (``sample_runs`` depends on it), while ``reports/``
    still holds the ``ci`` campaign's products; ``reports`` is their SHA-256 at that moment (path relative to the
    folder -> digest), what the archive must hold (the recorded campaigns overwrite the files later).
    """
    import hashlib

    work, _ = ci_run
    proc = run_snakemake(work, "--report", "report.zip", "--config", "campaign={kind: simulated, name: ci}")
    reports = {
        str(p.relative_to(work)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted((work / "reports").rglob("*"))
        if p.is_file()
    }
    return work / "report.zip", proc, reports
