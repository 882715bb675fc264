"""``stallscope simulate``: plan the campaign run sheet, simulate runs, validate generated files.

Subcommands::

    stallscope simulate plan --campaign thesis            # write config/campaigns/thesis.tsv (commit it)
    stallscope simulate run --campaign ci --run RUN_ID    # one run (what a Snakemake job does)
    stallscope simulate campaign --campaign ci --jobs 2   # every run of the sheet
    stallscope simulate validate --campaign ci            # read every file with the readers
"""

from __future__ import annotations

import sys
from pathlib import Path

from analysis.cli import add_json_option, emit


def add_parser(subparsers) -> None:
    """Register ``stallscope simulate`` and its subcommands ``plan``, ``run``, ``campaign``, ``validate``.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``stallscope`` command's subparsers (:mod:`analysis.cli`).
    """
    p = subparsers.add_parser(
        "simulate",
        help="rig simulator: raw instrument logs for the thesis programme",
        description="Rig simulator (thesis Chapter 2): plan a run sheet, write the raw logs the "
        "rig's instruments would write, read them back with the readers.",
    )
    sub = p.add_subparsers(dest="simulate_command", required=True)

    def common(sp):
        sp.add_argument(
            "--config",
            default=DEFAULT_CONFIG,
            help="stallscope config, validated with the workflow's schemas; its paths resolve against "
            "its folder (default: %(default)s, relative to the working directory)",
        )
        sp.add_argument(
            "--campaign", default=None, help="simulated campaign name (default: campaign.name of the config)"
        )
        add_json_option(sp, "a summary (paths, run counts)")

    sp = sub.add_parser("plan", help="write the run sheet config/campaigns/<campaign>.tsv from the programme")
    common(sp)
    sp.add_argument("--out", default=None, help="output path (default: <campaigns_dir>/<campaign>.tsv)")
    sp.set_defaults(func=_plan)

    for name, func, hlp in (
        ("run", _run, "simulate one or more runs"),
        ("campaign", _campaign, "simulate every run of the sheet"),
    ):
        sp = sub.add_parser(name, help=hlp)
        common(sp)
        if name == "run":
            sp.add_argument(
                "--run", dest="runs", action="append", required=True, help="run id of the run sheet (repeatable)"
            )
        sp.add_argument(
            "--raw-dir", default=None, help="folder of the raw run folders (default: <simulated_dir>/<campaign>/raw)"
        )
        sp.add_argument(
            "--truth-dir", default=None, help="folder of the ground truth (default: <simulated_dir>/<campaign>/truth)"
        )
        sp.add_argument("--jobs", type=int, default=1, help="runs simulated in parallel processes (default 1)")
        sp.set_defaults(func=func)

    sp = sub.add_parser("validate", help="read every generated file with the readers (analysis.rigdata.formats)")
    common(sp)
    sp.add_argument(
        "--raw-dir",
        default=None,
        help="folder of the raw run folders and runs.tsv (default: <simulated_dir>/<campaign>/raw)",
    )
    sp.set_defaults(func=_validate)


DEFAULT_CONFIG = "config/config.yaml"


def _setup(args):
    """The config, read and validated with the workflow's schemas (analysis.config), and the campaign name."""
    import errno

    from analysis.cli import config_base, resolve_config_paths
    from analysis.rig.campaign import load_config

    if args.config == DEFAULT_CONFIG and not Path(args.config).exists():
        raise FileNotFoundError(
            errno.ENOENT,
            "no such config file (the default --config is relative to the working "
            "directory: run in a stallscope checkout or pass --config FILE)",
            args.config,
        )
    cfg = resolve_config_paths(load_config(args.config), config_base(args.config))
    spec = cfg["campaign"]  # required by the schema, as its kind; a name only for a simulated campaign
    campaign = args.campaign or (spec.get("name") if spec["kind"] == "simulated" else None)
    if not campaign:
        raise ValueError(
            f"{args.config}: key 'campaign': expected a simulated campaign (or --campaign NAME), found {spec!r}"
        )
    return cfg, campaign


def _sheet_path(cfg, campaign):
    return Path(cfg["simulation"]["campaigns_dir"]) / f"{campaign}.tsv"  # a required key of the schema


def _plan(args) -> int:
    from analysis.model import Compressor
    from analysis.rig.campaign import plan_campaign
    from analysis.rigdata.formats import write_run_sheet
    from analysis.rigdata.description import RigConfig

    cfg, campaign = _setup(args)
    rig = RigConfig.from_yaml(cfg["simulation"]["rig"])
    comp = Compressor.from_yaml(cfg["model"]["compressor"])
    # progress on stderr: stdout holds only the result (text or --json -)
    df = plan_campaign(
        campaign, cfg["simulation"], cfg["model"], comp, rig, log=lambda msg: print(msg, file=sys.stderr)
    )
    out = Path(args.out) if args.out else _sheet_path(cfg, campaign)
    write_run_sheet(df, out)
    counts = {str(k): int(v) for k, v in df["kind"].value_counts().items()}
    return emit(
        args,
        {"run_sheet": str(out), "campaign": campaign, "n_runs": len(df), "kinds": counts},
        f"{out}: {len(df)} runs {counts}",
    )


def _dirs(args, cfg, campaign):
    from analysis.rigdata.campaign import resolve_campaign

    layout = resolve_campaign({**cfg, "campaign": {"kind": "simulated", "name": campaign}})
    raw = Path(args.raw_dir) if args.raw_dir else layout.raw
    truth = Path(getattr(args, "truth_dir", None) or layout.truth)
    return raw, truth


def _run(args) -> int:
    from analysis.rig.campaign import simulate_campaign
    from analysis.rigdata.formats import read_run_sheet

    cfg, campaign = _setup(args)
    sheet = read_run_sheet(_sheet_path(cfg, campaign))
    unknown = sorted(set(args.runs) - set(sheet["run_id"]))
    if unknown:
        raise ValueError(
            f"{_sheet_path(cfg, campaign)}: column 'run_id': expected the run(s) {unknown}, found no such rows"
        )
    raw, truth = _dirs(args, cfg, campaign)
    simulate_campaign(cfg, campaign, sheet, raw, truth, jobs=args.jobs, run_ids=set(args.runs), write_sheet=False)
    return emit(
        args,
        {"raw_dir": str(raw), "truth_dir": str(truth), "runs": list(args.runs)},
        f"{raw}: {len(args.runs)} run(s) simulated",
    )


def _campaign(args) -> int:
    from analysis.rig.campaign import simulate_campaign
    from analysis.rigdata.formats import read_run_sheet

    cfg, campaign = _setup(args)
    sheet = read_run_sheet(_sheet_path(cfg, campaign))
    raw, truth = _dirs(args, cfg, campaign)
    simulate_campaign(cfg, campaign, sheet, raw, truth, jobs=args.jobs)
    return emit(
        args,
        {"raw_dir": str(raw), "truth_dir": str(truth), "n_runs": len(sheet)},
        f"{raw}: {len(sheet)} runs simulated",
    )


def _validate(args) -> int:
    from analysis.rigdata.formats import read_run_sheet, validate_run

    cfg, campaign = _setup(args)
    raw, _ = _dirs(args, cfg, campaign)
    sheet = read_run_sheet(raw / "runs.tsv")
    n = 0
    for run_id in sheet["run_id"]:
        n += len(validate_run(raw / run_id)["files"])
    return emit(
        args, {"raw_dir": str(raw), "n_runs": len(sheet), "n_files": n}, f"{raw}: {len(sheet)} runs, {n} files valid"
    )
