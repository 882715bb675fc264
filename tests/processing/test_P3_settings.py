"""processing_defaults completes the same settings once per process (slice P3 of issue 11): each call still returns
the schema validator's own result, as a copy the caller may change."""

from __future__ import annotations

import copy

from analysis.config import validate_section
from analysis.processing import stages


def test_completed_settings_are_the_validators_and_a_fresh_copy():
    proc = {"n_harmonics": 3, "transfer": {"settle_s": 0.5}}
    reference = validate_section("processing", copy.deepcopy(proc), "processing settings")
    first = stages.processing_defaults(proc)
    assert first == reference
    first["transfer"]["settle_s"] = 99.0  # the caller's copy
    second = stages.processing_defaults(proc)
    assert second == reference and second is not first
    assert proc == {"n_harmonics": 3, "transfer": {"settle_s": 0.5}}  # unchanged


def test_changed_settings_are_completed_again():
    proc = {"transfer": {"settle_s": 0.5}}
    stages.processing_defaults(proc)
    proc["transfer"]["settle_s"] = 1.5
    assert stages.processing_defaults(proc)["transfer"]["settle_s"] == 1.5
    assert stages.processing_defaults({"transfer": {"settle_s": 2}})["transfer"]["settle_s"] == 2


def test_settings_that_are_not_plain_json_are_validated_each_time():
    assert stages._settings_key({"a": (1, 2)}) is None  # a tuple reads back as a list
    assert stages._settings_key({"a": float("nan")}) is None
    assert stages._settings_key({1: "x"}) is None  # an int key reads back as a str
    assert stages._settings_key({"a": [1, 2.0, True, None]}) == '{"a": [1, 2.0, true, null]}'
