"""The simulator's config defaults live in ``workflow/schemas/simulation.schema.yaml`` (``default:``), filled in by
``analysis.config.validate_config`` (the CLI) exactly as by Snakemake's ``snakemake.utils.validate`` (issue 12,
item 2; the pattern of tests/cli/test_config_defaults.py).

The expectations are the defaults the simulator's code used before they moved into the schema, copied from commit
77b43a1: ``git show 77b43a1:<file>`` for the files named — ``DEFAULT_SETTINGS`` of analysis/rig/runs/context.py
(merged under the ``simulation:`` section by ``RigSetup``; ``rig_model_settings`` read ``n_steady`` and
``n_perturbation`` from it) and the ``.get(key, default)`` calls of analysis/rig/campaign.py (the calibration
block, a programme's sections and forced sets) and analysis/rig/runs/dynamic.py (``forced_second_order``).
``campaigns_dir`` (``.get(..., "config/campaigns")`` in analysis/rig/cli.py) is a required key, not a default.
"""

import copy
import pytest
from schema_defaults import ROOT, SCHEMAS, lookup, project_config, snakemake_filled, without
from snakemake.utils import validate as snakemake_validate

from analysis.config import validate_config

CONTEXT = "analysis/rig/runs/context.py (DEFAULT_SETTINGS)"
CAMPAIGN = "analysis/rig/campaign.py"
# (key path under simulation:, the default in the code at 77b43a1, where it was); a path through a programme
# uses the project's ``ci`` programme (which gives every section), ints index its lists
OLD_DEFAULTS = [
    (("sim_rate_hz",), 1000.0, CONTEXT),
    (("preroll_s",), 2.0, CONTEXT),
    (("campaign_seed",), 1996, CONTEXT),
    (("campaign_start",), "1996-03-04T09:00:00", CONTEXT),
    (("n_steady",), 32, CONTEXT),
    (("n_perturbation",), 16, CONTEXT),
    (("process_noise",), {"p_t1_rms": 0.004, "harmonic_decay": 0.5, "p_s6_rms": 0.004, "f_min_rotor": 0.01}, CONTEXT),
    (("process_noise", "harmonic_decay"), 0.5, CONTEXT),
    (
        ("measurement_noise",),
        {"white_rms": 0.003, "one_over_f_rms": 0.003, "f_min_rotor": 0.01, "electronic_V": 0.0003},
        CONTEXT,
    ),
    (("measurement_noise", "electronic_V"), 0.0003, CONTEXT),
    (
        ("once_per_rev",),
        {"uniform": [0.0003, 0.0015, 0.0001, 0.0001], "per_dynamic_head": [0.001, 0.001, 0.002, 0.0008]},
        CONTEXT,
    ),
    (("modulation",), {"epsilon": 0.5}, CONTEXT),
    (("temperature",), {"mean_K": 295.15, "spread_K": 2.0, "drift_K_per_hour": 0.5}, CONTEXT),
    (
        ("calibration",),
        {"speeds_rpm": [600.0, 1500.0, 2400.0], "flows": [0.50, 0.60, 0.78], "record_s": 2.0, "turbulence_rms": 0.004},
        CONTEXT,
    ),
    (("calibration", "speeds_rpm"), [600.0, 1500.0, 2400.0], CAMPAIGN),
    (("calibration", "flows"), [0.5, 0.6, 0.78], CAMPAIGN),
    (("calibration", "record_s"), 2.0, CAMPAIGN),
    (
        ("stall_model",),
        {
            "phi_branch": 0.30,
            "phi_valley": 0.10,
            "psi_valley": 0.35,
            "reverse_curvature": 5.0,
            "grid_step": 0.0005,
            "detect_drop": 0.08,
            "post_stall_s": 2.0,
        },
        CONTEXT,
    ),
    (("stall_model", "grid_step"), 0.0005, CONTEXT),
    (("rig_variants",), {}, CONTEXT),
    (("forced_second_order",), [], "analysis/rig/runs/dynamic.py"),
    (("programmes", "ci", "calibration", "distortions"), [], CAMPAIGN),
    (("programmes", "ci", "steady", "distortions"), [], CAMPAIGN),
    (("programmes", "ci", "steady", "speed_line_flows"), [], CAMPAIGN),
    (("programmes", "ci", "steady", "record_s"), 2.0, CAMPAIGN),
    (("programmes", "ci", "steady", "profiles", "distortions"), [], CAMPAIGN),
    (("programmes", "ci", "forced", "settle_s"), 5.0, CAMPAIGN),
    (("programmes", "ci", "forced", "duration_s"), 10.0, CAMPAIGN),
    (("programmes", "ci", "forced", "frequencies"), [], CAMPAIGN),
    (("programmes", "ci", "forced", "sets"), [], CAMPAIGN),
    (("programmes", "ci", "forced", "reference_sets"), [], CAMPAIGN),
    (("programmes", "ci", "forced", "sets", 0, "controller"), "none", CAMPAIGN),
    (("programmes", "ci", "forced", "sets", 0, "rig_variant"), "nominal", CAMPAIGN),
    (("programmes", "ci", "forced", "sets", 0, "directions"), ["counter"], CAMPAIGN),
    (("programmes", "ci", "forced", "sets", 0, "amplitude_scales"), [1.0], CAMPAIGN),
    (("programmes", "ci", "closed_loop", "distortions"), [], CAMPAIGN),
    (("programmes", "ci", "closed_loop", "controllers"), [], CAMPAIGN),
    (("programmes", "ci", "stall", "distortions"), [], CAMPAIGN),
]


def _without(cfg: dict, path) -> dict:
    """``cfg`` with the key ``simulation.<path>`` deleted if given (a copy)."""
    cfg = copy.deepcopy(cfg)
    cfg["simulation"] = without(cfg["simulation"], [path])
    return cfg


def _lookup(cfg: dict, path):
    return lookup(cfg["simulation"], path)


def _snakemake_validated(cfg: dict) -> dict:
    return snakemake_filled(cfg, "simulation")


@pytest.mark.parametrize(
    "path, old, where", OLD_DEFAULTS, ids=lambda v: ".".join(map(str, v)) if isinstance(v, tuple) else None
)
def test_schema_default_equals_the_codes_old_default(path, old, where):
    cli = validate_config(_without(project_config(), path))
    smk = _snakemake_validated(_without(project_config(), path))
    assert _lookup(cli, path) == old, f"simulation.{'.'.join(map(str, path))}: the code's default was {old!r} ({where})"
    assert _lookup(smk, path) == old, "Snakemake's validate fills a different default"


def test_cli_and_workflow_fill_the_same_simulation_section():
    """A simulation section of only its required keys and a programme of bare sections is completed identically
    by the CLI's validate_config and Snakemake's validate, and the project's config is valid as it is."""
    sim = project_config()["simulation"]
    bare = {
        "campaigns_dir": sim["campaigns_dir"],
        "rig": sim["rig"],
        "programmes": {
            "p": {
                "calibration": {},
                "steady": {"profiles": {}},
                "forced": {"sets": [{"distortions": ["d19"], "harmonics": [1], "offsets_pct": [7.0]}]},
                "closed_loop": {},
                "stall": {},
            }
        },
    }
    cli = validate_config({**project_config(), "simulation": copy.deepcopy(bare)})["simulation"]
    smk = copy.deepcopy(bare)
    snakemake_validate(smk, schema=str(SCHEMAS / "simulation.schema.yaml"))
    assert cli == smk
    assert cli["programmes"]["p"]["forced"]["sets"][0]["controller"] == "none"
    full = project_config()
    assert validate_config(copy.deepcopy(full))["simulation"] == _snakemake_validated(copy.deepcopy(full))["simulation"]


def test_a_programme_plans_only_the_sections_it_gives():
    """A section a programme leaves out plans no runs (the planner's old ``prog.get(section, {})``)."""
    from analysis.model import Compressor
    from analysis.rig.campaign import plan_campaign
    from analysis.rigdata.description import RigConfig

    cfg = project_config()
    cfg["simulation"]["programmes"] = {"p": {"calibration": {"distortions": ["d19"]}, "steady": {}}}
    validate_config(cfg)
    comp = Compressor.from_yaml(ROOT / cfg["model"]["compressor"])
    rig = RigConfig.from_yaml(ROOT / cfg["simulation"]["rig"])
    sheet = plan_campaign("p", cfg["simulation"], cfg["model"], comp, rig, log=lambda *a: None)
    assert list(sheet["kind"]) == ["calibration"] * 3
    assert list(sheet["rotor_speed_rpm"]) == cfg["simulation"]["calibration"]["speeds_rpm"]
