"""``stallscope process RUN_DIR --calibration CAL.json``: one run folder through the workflow's processing chain.

ingest (:func:`analysis.processing.stages.run_ingest`) -> calibrate with the given calibration, decompose into
complex harmonics, spectra and the run report (:func:`analysis.processing.steps.process_run`) -- the same functions,
with the same settings from the config's ``processing:`` section, as the workflow's batch jobs
(``processing_batch_<batch>``, :func:`analysis.processing.steps.process_batch`), for one run folder without a Snakefile
target. Outputs (atomic) in ``--out DIR``::

    DIR/interim.h5      physical units, clocks aligned (data/interim/<campaign>/<run>.h5 of the workflow)
    DIR/processed.h5    calibrated flow coefficients and harmonics (data/processed/<campaign>/runs/<run>.h5)
    DIR/spectrum.npz    PSDs of the harmonics (data/processed/<campaign>/spectra/<run>.npz)
    DIR/report.html     the run report (reports/runs/<run>/report.html)

The run's row of the run sheet comes from ``<RUN_DIR>/../runs.tsv`` (the campaign's sheet), or ``--run-sheet``.
"""

from __future__ import annotations

import logging
from pathlib import Path

from analysis.cli import add_json_option, emit

__all__ = ["add_parser", "process_run_folder", "processing_settings"]

#: run kinds calibrated and decomposed into harmonics, and those with spectra (as workflow/rules/processing_common.smk)
DYNAMIC_KINDS = ("noise", "stall", "forced")
SPECTRAL_KINDS = ("noise", "stall")


def add_parser(subparsers) -> None:
    """Register ``stallscope process RUN_DIR --calibration CAL.json`` (options ``--out``, ``--config``,
    ``--run-sheet``, ``--verbose``, ``--json [FILE]``) and set ``func`` to its handler.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        What :func:`analysis.cli.build_parser` got from ``add_subparsers``; the ``process`` parser is added to it.
    """
    p = subparsers.add_parser(
        "process",
        help="process one run folder: ingest, calibrate, harmonics, spectra, run report",
        description="Process one raw run folder (docs/raw-formats.md) with a given hot-wire calibration, exactly as "
        "the workflow does for every run of a campaign: ingest -> calibrate -> complex harmonics -> "
        "spectra (noise and stall runs) -> the run report. Nothing is written inside the campaign folder.",
    )
    p.add_argument("run_dir", metavar="RUN_DIR", help="the run folder (manifest.yaml and the instrument logs)")
    p.add_argument(
        "--calibration",
        required=True,
        metavar="CAL.json",
        help="hot-wire calibration JSON (the workflow's data/processed/<campaign>/calibration.json)",
    )
    p.add_argument(
        "--out", default=None, metavar="DIR", help="output folder (default: ./<run_id> in the working directory)"
    )
    p.add_argument(
        "--config",
        default=None,
        metavar="FILE",
        help="config whose processing: section gives the settings (its paths resolve against its folder); "
        "default: every setting at its default, the packaged MIT rig and compressor",
    )
    p.add_argument(
        "--run-sheet",
        default=None,
        metavar="TSV",
        help="the campaign's run sheet (default: runs.tsv next to RUN_DIR, if there is one)",
    )
    p.add_argument(
        "--verbose", action="store_true", help="log every stage's progress and flags on stderr (default: errors only)"
    )
    add_json_option(p, "a summary (outputs, kind, flags)")
    p.set_defaults(func=_cmd_process)


def processing_settings(config_path=None) -> dict:
    """The ``processing:`` section of a config (paths resolved against the config's folder), or the defaults.

    Every setting the section leaves out has the default of ``workflow/schemas/processing.schema.yaml`` (filled in
    by :func:`analysis.config.validate_config`, as the workflow's), except the rig and compressor descriptions: a
    config that does not name them, or no config, gets the packaged ones (:mod:`analysis.resources`), so that the
    command works from any folder.

    Parameters
    ----------
    config_path : str or Path, optional
        The config file (YAML with a ``processing:`` section); None for every setting at its default.

    Returns
    -------
    dict
        The complete processing section: every key the schema defaults, ``rig`` and ``compressor`` as paths.

    Raises
    ------
    ValueError
        The config is invalid or has no ``processing:`` section.
    """
    from analysis import resources
    from analysis.processing.stages import processing_defaults

    packaged = {"rig": str(resources.default_rig()), "compressor": str(resources.default_compressor())}
    if config_path is None:
        return processing_defaults(packaged)
    from analysis.cli import read_config
    from analysis.config import load_yaml

    cfg = read_config(config_path)
    if "processing" not in cfg:
        raise ValueError(f"{config_path}: key 'processing': expected the processing section, found none")
    given = load_yaml(config_path, what="config file")["processing"]  # the keys set, before the schema's defaults
    return {**cfg["processing"], **{k: v for k, v in packaged.items() if k not in given}}


def _check_out(out: Path, run_dir: Path) -> None:
    """Refuse an output folder inside the campaign folder (recorded campaigns are never written)."""
    campaign = run_dir.resolve().parent
    o = out.resolve()
    if o == campaign or campaign in o.parents:
        raise ValueError(
            f"--out {out}: expected a folder outside the campaign folder {campaign} "
            "(a recorded campaign is only read), found one inside it"
        )
    if o.exists() and not o.is_dir():
        raise ValueError(f"--out {out}: expected a folder, found a file")


def process_run_folder(run_dir, calibration, out_dir, proc: dict, *, run_sheet=None) -> dict:
    """Run one run folder through ingest -> calibration -> harmonics -> spectra -> run report.

    Parameters
    ----------
    run_dir : path
        The raw run folder.
    calibration : path
        Calibration JSON (:func:`analysis.processing.stages.run_calibration`).
    out_dir : path
        Output folder (created); files ``interim.h5``, ``processed.h5``, ``spectrum.npz``, ``report.html``.
    proc : dict
        The config's ``processing:`` section (paths absolute or relative to the working directory).
    run_sheet : path, optional
        The campaign's run sheet (default ``<run_dir>/../runs.tsv``).

    Returns
    -------
    dict
        ``run_id``, ``kind``, ``outputs`` (name -> path), ``flags``, ``unusable`` (reason or None).
    """
    from analysis.processing.ingest import read_interim
    from analysis.processing.stages import run_ingest
    from analysis.processing.steps import process_run

    run_dir, out_dir = Path(run_dir), Path(out_dir)
    calibration = Path(calibration)
    if not calibration.is_file():
        raise FileNotFoundError(
            2,
            "no such calibration file"
            if not calibration.exists()
            else "expected a calibration JSON file, found a directory",
            str(calibration),
        )
    out_dir.mkdir(parents=True, exist_ok=True)
    outputs = {"interim": out_dir / "interim.h5"}
    # ingest (the workflow: processing_ingest_<batch> / processing_batch_<batch>)
    run_ingest(
        run_dir,
        outputs["interim"],
        checks=proc.get("consistency"),
        rig=proc["rig"],
        plausibility=proc.get("plausibility"),
        run_sheet=run_sheet,
    )
    data = read_interim(outputs["interim"])
    kind = str(data.run.get("kind", ""))
    # the workflow's chain after ingest (analysis.processing.steps.process_run, as its batch jobs run it)
    if kind in DYNAMIC_KINDS:
        outputs["processed"] = out_dir / "processed.h5"
    if kind in SPECTRAL_KINDS:
        outputs["spectrum"] = out_dir / "spectrum.npz"
    outputs["report"] = out_dir / "report.html"
    res = process_run(outputs, proc, calibration)
    flags = res["flags"] if res["flags"] is not None else list(data.flags)
    unusable = res["unusable"]
    return {
        "run_id": data.run_id,
        "kind": kind,
        "outputs": {k: str(v) for k, v in outputs.items()},
        "flags": flags,
        "unusable": unusable,
    }


def _cmd_process(args) -> int:
    # the flags are in the output (text, --json, the report); stderr gets errors only, or every stage's log
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.ERROR, format="stallscope: %(levelname)s: %(name)s: %(message)s"
    )
    run_dir = Path(args.run_dir)
    if not run_dir.is_dir():
        raise FileNotFoundError(
            2, "no such run folder" if not run_dir.exists() else "expected a run folder, found a file", str(run_dir)
        )
    out = Path(args.out) if args.out else Path.cwd() / run_dir.resolve().name
    _check_out(out, run_dir)
    proc = processing_settings(args.config)
    res = process_run_folder(run_dir, args.calibration, out, proc, run_sheet=args.run_sheet)
    lines = [
        f"{res['run_id']} ({res['kind']}): {len(res['flags'])} flag(s)"
        + (f"; UNUSABLE: {res['unusable']}" if res["unusable"] else "")
    ]
    lines += [f"  flag: {f}" for f in res["flags"]]
    lines += [f"  {name}: {path}" for name, path in res["outputs"].items()]
    return emit(args, res, "\n".join(lines))
