"""One scratch copy of the checkout per test session for the workflow tests (``scratch_checkout``).

The ``ci`` simulated campaign (test_ci_workflow.py) runs first in it, the recorded campaigns
(test_recorded_campaign.py) after it in the same folder: the model-stage products do not depend on the
campaign, so the second workflow reuses them (Snakemake's own up-to-date checks decide) and only the
campaign's stages run again.
"""
from __future__ import annotations

from pathlib import Path

import pytest
from scratch import copy_checkout


@pytest.fixture(scope="session")
def scratch_checkout(tmp_path_factory) -> Path:
    work = tmp_path_factory.mktemp("workflow")
    copy_checkout(work)
    return work
