"""The processing settings' defaults live in workflow/schemas/processing.schema.yaml (``default:``), filled in by
``analysis.config.validate_config`` (the CLI, the workflow) exactly as by Snakemake's ``snakemake.utils.validate``.

The expectations are the defaults the processing code used before they moved into the schema (issue 12, item 2),
copied from the ``.get(key, default)`` calls of commit 77b43a1: ``git show 77b43a1:<file>`` for the files named.
(``stall.limit`` fell back to ``spectra.stall_limit`` in steps.py and to 0.15 in recovery.py: both 0.15.)
"""

import copy

import pytest
from schema_defaults import ROOT, SCHEMAS, cli_filled, lookup, project_config, without
from snakemake.utils import validate as snakemake_validate


from analysis.processing.stages import processing_defaults

STEPS, STAGES = "analysis/processing/steps.py", "analysis/processing/stages.py"
# (key path in config processing, the default in the code at 77b43a1, where it was)
OLD_DEFAULTS = [
    (("compressor",), "config/compressors/mit_three_stage.yaml", f"{STEPS} (DEFAULT_COMPRESSOR), {STAGES}"),
    (("rig",), "config/rigs/mit_three_stage.yaml", STAGES),
    (("main_distortion",), "d19", STEPS),
    (("n_harmonics",), 3, STEPS),
    (("agv_sectors",), True, STEPS),
    (("nominal_wheel_speed_m_s",), 72.0, STEPS),
    (("on_unusable_run",), "flag", STEPS),
    (("calibration", "temperature_correction"), True, STEPS),
    (("calibration", "max_out_of_range"), 0.2, STEPS),
    (("spectra", "nperseg"), 1024, STEPS),
    (("spectra", "stall_limit"), 0.15, STEPS),
    (("spectra", "prestall_revs"), 2400, STEPS),
    (("stall", "limit"), 0.15, f"{STEPS}, analysis/processing/recovery.py"),
    (("stall", "hold_revs"), 20, STEPS),
    (("stall", "phase_window_tau"), [-15.0, -5.0], f"{STEPS}, analysis/processing/stall.py"),
    (("figures", "model_points"), 161, STEPS),
    (("transfer", "settle_s"), 0.0, "analysis/processing/run_report.py"),
    (("transfer", "mode"), "trim", "analysis/processing/run_report.py"),
    (("transfer", "anti_alias", "order"), 4, "analysis/processing/pipeline.py"),
    (("transfer", "anti_alias", "cutoff_hz"), 200.0, "analysis/processing/pipeline.py"),
]
# a whole block left out: its defaults (run_report.py: the anti-alias filter when ``transfer`` had none)
OLD_BLOCK_DEFAULTS = [
    (("transfer", "anti_alias"), {"order": 4, "cutoff_hz": 200.0}, "analysis/processing/run_report.py")
]


def _processing() -> dict:
    return project_config()["processing"]


def _cli(proc: dict) -> dict:
    cfg = project_config()
    cfg["processing"] = proc
    return cli_filled(cfg)["processing"]


def _snakemake(proc: dict) -> dict:
    snakemake_validate(proc, schema=str(SCHEMAS / "processing.schema.yaml"))
    return proc


@pytest.mark.parametrize(
    "path, old, where", OLD_DEFAULTS + OLD_BLOCK_DEFAULTS, ids=lambda v: ".".join(v) if isinstance(v, tuple) else None
)
@pytest.mark.parametrize(
    "fill", [_cli, _snakemake, processing_defaults], ids=["validate_config", "snakemake", "helper"]
)
def test_schema_default_equals_the_codes_old_default(path, old, where, fill):
    proc = fill(without(_processing(), [path]))
    assert lookup(proc, path) == old, f"processing.{'.'.join(path)}: the code's default was {old!r} ({where})"


def test_an_empty_section_gets_every_old_default_the_same_way():
    """``processing: {}``: validate_config, Snakemake's validate and processing_defaults give the same section,
    with every default the code had (whole blocks created with their keys' defaults)."""
    cli, smk, helper = _cli({}), _snakemake({}), processing_defaults({})
    assert cli == smk == helper
    for path, old, where in OLD_DEFAULTS + OLD_BLOCK_DEFAULTS:
        assert lookup(cli, path) == old, where


def test_the_projects_config_keeps_its_values():
    """The project's section: the three fillers agree; every value it sets is kept (only keys it leaves out,
    such as ``nominal_wheel_speed_m_s``, are added)."""
    full = _processing()
    out = processing_defaults(full)
    assert _cli(copy.deepcopy(full)) == _snakemake(copy.deepcopy(full)) == out
    assert {k: out[k] for k in full} == full


def test_processing_defaults_keeps_set_values_and_leaves_its_argument_alone():
    given = {"transfer": {"anti_alias": None, "mode": "strict"}, "stall": {"limit": 0.2}}
    before = copy.deepcopy(given)
    out = processing_defaults(given)
    assert given == before
    assert out["transfer"]["anti_alias"] is None and out["transfer"]["mode"] == "strict"
    assert out["stall"] == {"limit": 0.2, "hold_revs": 20, "phase_window_tau": [-15.0, -5.0]}
    with pytest.raises(ValueError, match=r"unknown key 'n_harmonic' \(did you mean 'n_harmonics'\?\)"):
        processing_defaults({"n_harmonic": 3})


def test_cli_settings_default_to_the_packaged_rig_and_compressor(tmp_path):
    """`stallscope process` without --config, or with a config that names no rig or compressor: the packaged
    descriptions (the schema's relative defaults mean the workflow folder); every other setting the schema's."""
    from analysis import resources
    from analysis.processing.cli import processing_settings

    packaged = {"rig": str(resources.default_rig()), "compressor": str(resources.default_compressor())}
    assert processing_settings() == {**processing_defaults({}), **packaged}
    cfg = project_config()
    cfg["model"]["compressor"] = str(ROOT / cfg["model"]["compressor"])
    del cfg["processing"]["rig"], cfg["processing"]["compressor"], cfg["processing"]["stall"]
    (tmp_path / "c.yaml").write_text(__import__("yaml").safe_dump(cfg))
    proc = processing_settings(tmp_path / "c.yaml")
    assert proc["rig"] == packaged["rig"] and proc["compressor"] == packaged["compressor"]
    assert proc["stall"] == {"limit": 0.15, "hold_revs": 20, "phase_window_tau": [-15.0, -5.0]}
