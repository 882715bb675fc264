"""Workflow steps of the processing stage: one job per batch of runs (called through :mod:`analysis.jobs`).

A batch job runs the per-run drivers of :mod:`analysis.processing.stages` for each run of its batch
(:func:`analysis.processing.campaign.plan_batches`) in one process, so that the fixed cost of a job (process start,
imports) is paid once per batch. Each run's products are its own files, written atomically, exactly as a one-run
job would write them. Progress is logged per run.

A run that cannot be processed does not stop the others: every run of the batch is tried, and the job then fails
with one error that names each failed run and why (Snakemake removes the batch's outputs; nothing is "fixed").
Runs that *can* be processed but give an unusable product are flagged, not failed (``on_unusable_run``).
"""
from __future__ import annotations

import logging

from analysis.processing import ProcessingError

log = logging.getLogger(__name__)

__all__ = ["ingest_batch", "process_batch", "process_run", "BatchError"]


class BatchError(ProcessingError):
    """One or more runs of a batch could not be processed (the message lists each run and its error)."""


def _each_run(job, what: str, func) -> None:
    """Call ``func(entry)`` for each run of ``job.params.runs``; report progress; raise one error for all failures."""
    from analysis.jobs import progress

    runs = job.params.runs
    failed = []
    for i, entry in enumerate(runs, start=1):
        status = ""
        try:
            func(entry)
        except Exception as exc:  # noqa: BLE001 - collected and re-raised below as one error naming every run
            log.error("%s: %s failed: %s: %s", entry["run_id"], what, type(exc).__name__, exc)
            failed.append(f"{entry['run_id']}: {type(exc).__name__}: {exc}")
            status = " FAILED"
        progress(i, len(runs), f"{what} {entry['run_id']}{status}")
    if failed:
        raise BatchError(f"{job.name}: {len(failed)} of {len(runs)} run(s) failed to {what}:\n  " + "\n  ".join(failed))


def _ingest_settings(settings: dict) -> dict:
    """The ingest settings with the rig description read once for the whole batch (not once per run)."""
    from analysis.rigdata.description import RigConfig

    return {**settings, "rig": RigConfig.from_yaml(settings["rig"])}


def _ingest(entry: dict, settings: dict) -> None:
    from analysis.processing.stages import run_ingest

    run_ingest(entry["run_dir"], entry["interim"], checks=settings.get("consistency"), rig=settings["rig"],
               plausibility=settings.get("plausibility"))


def ingest_batch(job) -> None:
    """Ingest every run of the batch (raw run folder -> interim HDF5).

    ``job.params``: ``runs`` (list of ``{"run_id", "run_dir", "interim", ...}``), ``ingest_settings``
    (``{"rig": path, "plausibility": ..., "consistency": ...}``, config ``processing``).
    """
    settings = _ingest_settings(job.params.ingest_settings)
    _each_run(job, "ingest", lambda entry: _ingest(entry, settings))


def process_run(entry: dict, proc: dict, calibration, *, rig: dict | None = None) -> dict:
    """Calibrate, decompose, spectra and report one ingested run (the chain after ingest, for one run).

    Parameters
    ----------
    entry : dict
        ``interim`` (the run's interim HDF5), ``report`` (HTML to write) and, where the run's kind has them,
        ``processed`` (noise, stall, forced: calibrated harmonics) and ``spectrum`` (noise, stall).
    proc : dict
        Config ``processing`` (``rig``, ``compressor``, ``n_harmonics``, ``calibration``, ``agv_sectors``,
        ``on_unusable_run``, ``spectra``, ``transfer``).
    calibration : path
        The calibration JSON (:func:`analysis.processing.stages.run_calibration`).
    rig : dict, optional
        :func:`analysis.processing.stages.rig_settings` of ``proc`` (pass it when processing many runs).

    Returns
    -------
    dict
        ``flags`` (list of str) and ``unusable`` (the reason, or None) of the processed run (the interim file's
        flags for a run without harmonics).
    """
    from analysis.processing.run_report import write_run_report
    from analysis.processing.stages import rig_settings, run_process, run_spectra_stage

    rig = rig or rig_settings(proc)
    cal_cfg = proc.get("calibration", {})
    spec_cfg = proc.get("spectra", {})
    inputs = {"interim": str(entry["interim"]), "calibration": str(calibration)}
    result = {"flags": None, "unusable": None}
    if entry.get("processed"):
        p = run_process(entry["interim"], calibration, entry["processed"], mean_radius_m=rig["mean_radius_m"],
                        n_max=proc.get("n_harmonics", 3),
                        hw_cfg=rig["hotwire"] if cal_cfg.get("temperature_correction", True) else None,
                        max_out_of_range=cal_cfg.get("max_out_of_range", 0.2),
                        vane_sector_deg=rig["vane_sector_deg"] if proc.get("agv_sectors", True) else None,
                        on_unusable=proc.get("on_unusable_run", "flag"))
        inputs["processed"] = str(entry["processed"])
        result = {"flags": list(p.flags), "unusable": p.unusable or None}
    if entry.get("spectrum"):
        run_spectra_stage(entry["processed"], entry["spectrum"], nperseg=spec_cfg.get("nperseg", 1024),
                          stall_limit=spec_cfg.get("stall_limit", 0.15), prestall_revs=spec_cfg.get("prestall_revs", 2400))
        inputs["spectrum"] = str(entry["spectrum"])
    write_run_report(inputs, entry["report"], proc)
    return result


def process_batch(job) -> None:
    """Ingest (if the batch has ``ingest_settings``), calibrate, decompose, spectra and report every run.

    ``job.params``: ``runs`` — per run ``run_id``, ``kind``, ``interim``, ``report``, and where the kind has them
    ``run_dir`` (to ingest), ``processed`` (noise, stall, forced), ``spectrum`` (noise, stall); ``calibration``
    (the calibration JSON); ``settings`` (config ``processing``, as :func:`process_run`).
    """
    from analysis.processing.stages import rig_settings

    proc = dict(job.params.settings)
    ingest_settings = job.params.get("ingest_settings")
    ingest_settings = _ingest_settings(ingest_settings) if ingest_settings else None
    calibration = job.params.calibration
    rig = rig_settings(proc)

    def one(entry: dict) -> None:
        if ingest_settings:
            _ingest(entry, ingest_settings)
        process_run(entry, proc, calibration, rig=rig)

    _each_run(job, "process", one)
