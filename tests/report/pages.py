"""A small reports folder for the page tests: index, two run reports, the recovery page (a few seconds to build).

Not a workflow run: a hand-written catalog of five products (figures of known pixel size, a short, a long and a
wide table, a page, a product that does not apply to the campaign), a data-quality table and a log with known
warnings, two forced runs from ``tests/processing/synthetic_raw.py`` processed into run reports, and the
recovery page rendered from a hand-written result with one exactly-zero truth.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "processing"))

import synthetic_raw as syn  # noqa: E402

#: pixel sizes of the fixture figures (matplotlib figsize x dpi, no tight bbox)
FIGURES = {"fig_3_1": (640, 480), "fig_4_1": (2000, 900)}
RECORD_S = 10.0
LOG_LINES = [
    "INFO analysis.processing.stages: f001: processed",
    "WARNING analysis.processing.stages: f002: hot-wire 3: 1.2 % of samples outside the calibrated range",
    "WARNING analysis.processing.stages: f002: hot-wire 7: 0.4 % of samples outside the calibrated range",
    "/x/analysis/sysid/fit.py:272: FitWarning: fit did not converge after 200 iterations",
    "ERROR analysis.processing.stages: s003: 5 usable wires (< 7)",
]


@dataclass
class Pages:
    reports: Path
    index: Path
    run_reports: dict
    recovery: Path
    logs: Path
    sheet: pd.DataFrame


def _figure(path: Path, size_px: tuple[int, int], panels: int = 1) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, panels, figsize=(size_px[0] / 100, size_px[1] / 100), dpi=100, squeeze=False)
    for k, ax in enumerate(axes[0]):
        ax.plot(np.linspace(0, 1, 50), np.sin(np.linspace(0, 6, 50) + k))
        ax.set_title(f"panel {k + 1}")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)  # no bbox_inches: the file has exactly size_px
    plt.close(fig)


def _catalog(folder: Path) -> None:
    import yaml

    entries = [
        {
            "id": "fig_3_1",
            "title": "A model figure",
            "caption": "Sine curves; psi_i and phi*.",
            "files": ["figures/fig_3_1.png", "figures/fig_3_1.svg"],
        },
        {
            "id": "fig_4_1",
            "title": "A 17-panel figure",
            "caption": "Many small panels.",
            "files": ["figures/fig_4_1.png"],
        },
        {
            "id": "table_3_1",
            "title": "A short table",
            "caption": "Three rows.",
            "files": ["tables/table_3_1.csv", "tables/table_3_1.md"],
        },
        {
            "id": "table_4_1",
            "title": "A long table",
            "caption": "Sixty rows, forty shown.",
            "files": ["tables/table_4_1.csv"],
        },
        {
            "id": "wide_table",
            "chapter": "4",
            "title": "A wide table",
            "caption": "Fourteen columns with long names.",
            "files": ["tables/wide_table.md"],
        },
        {
            "id": "processing_recovery",
            "chapter": "campaign",
            "title": "Ground-truth recovery",
            "caption": "Simulated only.",
            "files": ["processing/recovery.html"],
            "campaign_kinds": ["simulated"],
        },
        {
            "id": "table_E_2",
            "title": "A product of recorded campaigns only",
            "caption": "Not made here.",
            "files": ["tables/table_E_2.csv"],
            "campaign_kinds": ["recorded"],
        },
        {
            "id": "data_quality",
            "chapter": "campaign",
            "title": "Data quality",
            "caption": "Every run.",
            "files": ["tables/data_quality.csv"],
        },
    ]
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "test.yaml").write_text(yaml.safe_dump(entries, sort_keys=False))


def _run_sheet(rows: list[dict], path: Path) -> pd.DataFrame:
    from analysis.rigdata.formats import RUN_SHEET_COLUMNS, read_run_sheet, write_run_sheet

    full = []
    for r in rows:
        row = {c: r.get(c, np.nan) for c in RUN_SHEET_COLUMNS}
        row.update({"rotor_speed_rpm": 60 * syn.F_ROT, "screen_step_deg": np.nan, "seed": -1, "rig_variant": "nominal"})
        row.update({k: v for k, v in r.items() if k in RUN_SHEET_COLUMNS})
        full.append(row)
    write_run_sheet(pd.DataFrame(full, columns=list(RUN_SHEET_COLUMNS)), path)
    return read_run_sheet(path)


def recovery_result() -> dict:
    """A hand-written recovery result: one strong point, one exactly-zero truth (uniform flow, p != q)."""
    return {
        "kings_law": {
            "wires": [
                {"wire": w, "ok": True, "rms_pct": 0.2 + 0.01 * w, "max_pct": 0.5, "n_fit": 0.42, "n_true": 0.42}
                for w in range(16)
            ],
            "rms_pct_max": 0.35,
        },
        "first_mode": [{"run_id": "n002", "psd_first_mode": 0.3825, "model_first_mode": 0.3859, "error": -0.0034}],
        "transfer_functions": {
            "points": [
                {
                    "opset": "o1",
                    "run_id": "f001",
                    "p": 1,
                    "q": 1,
                    "frequency": 0.4,
                    "measured": [0.30, -0.21],
                    "std": 0.01,
                    "truth": [0.30, -0.20],
                    "truth_continuum": [0.3, -0.2],
                    "truth_db": 20 * np.log10(abs(0.3 - 0.2j)),
                    "z": 1.0,
                    "closed_loop": False,
                    "separable": True,
                    "degraded": False,
                },
                {
                    "opset": "o1",
                    "run_id": "f001",
                    "p": 2,
                    "q": 1,
                    "frequency": 0.4,
                    "measured": [1e-4, 2e-4],
                    "std": 0.01,
                    "truth": [0.0, 0.0],
                    "truth_continuum": [0.0, 0.0],
                    "truth_db": float("-inf"),
                    "z": 0.02,
                    "closed_loop": False,
                    "separable": True,
                    "degraded": False,
                },
                {
                    "opset": "o1",
                    "run_id": "f001",
                    "p": 3,
                    "q": 1,
                    "frequency": 0.4,
                    "measured": [1e-4, 0.0],
                    "std": 0.01,
                    "truth": [1e-17, 0.0],
                    "truth_continuum": [0.0, 0.0],
                    "truth_db": -340.0,
                    "z": 0.01,
                    "closed_loop": False,
                    "separable": True,
                    "degraded": False,
                },
            ],
            "n_strong": 1,
            "n_within": 1,
            "fraction_within": 1.0,
            "threshold_db": -40.0,
            "k_std": 2.5,
            "n_flagged_not_separable": 0,
            "n_flagged_within": 0,
            "std_calibration": {"n": 1, "mean_z2": 1e-4, "fraction_beyond": 0.0, "fraction_beyond_gaussian": 0.00193},
            "std_calibration_by_band": {
                "0-0.5": {"n": 1, "mean_z2": 1e-4, "fraction_beyond": 0.0, "fraction_beyond_gaussian": 0.00193},
                ">0.5": {
                    "n": 0,
                    "mean_z2": float("nan"),
                    "fraction_beyond": float("nan"),
                    "fraction_beyond_gaussian": 0.00193,
                },
            },
            "std_calibration_by_opset": {
                "o1": {
                    "n": 1,
                    "mean_z2": 1e-4,
                    "fraction_beyond": 0.0,
                    "fraction_beyond_gaussian": 0.00193,
                }
            },
        },
        "closed_loop": [],
        "closed_loop_mimo": [],
        "stall": [
            {"run_id": "s003", "truth_stall_time_s": 13.3, "truth_setpoint_at_stall": 0.47, "model_stall_point": 0.47}
        ],
    }


def build_pages(root: Path) -> Pages:
    """Write the fixture reports folder under ``root`` and build its three kinds of page."""
    from analysis.processing import ingest, pipeline
    from analysis.processing.recovery import render_recovery_page
    from analysis.processing.run_report import write_run_report
    from analysis.report.index import build_index
    from analysis.report.io import write_table

    reports, logs = root / "reports", root / "logs"
    _figure(reports / "figures" / "fig_3_1.png", FIGURES["fig_3_1"])
    (reports / "figures" / "fig_3_1.svg").write_text("<svg xmlns='http://www.w3.org/2000/svg'/>")
    _figure(reports / "figures" / "fig_4_1.png", FIGURES["fig_4_1"], panels=17)
    write_table(
        pd.DataFrame(
            {"quantity": ["a", "b", "c"], "thesis": [0.46, 0.462, 0.469], "stallscope": [0.4612, 0.4623, 0.4702]}
        ),
        reports / "tables" / "table_3_1.csv",
    )
    write_table(
        pd.DataFrame({"k": range(60), "value": np.linspace(0, 1, 60)}),
        reports / "tables" / "table_4_1.csv",
        markdown=False,
    )
    cols = [f"a rather long column name number {k}" for k in range(14)]
    (reports / "tables" / "wide_table.md").write_text(
        "| "
        + " | ".join(cols)
        + " |\n|"
        + "---|" * len(cols)
        + "\n| "
        + " | ".join(f"{k * 1.2345:.4g}" for k in range(14))
        + " |\n"
    )
    _catalog(root / "report" / "catalog")
    (root / "report" / "chapters.yaml").write_text((REPO / "workflow" / "report" / "chapters.yaml").read_text())

    # two forced runs (one with a dead wire and a drop-out burst) processed into run reports; a stall run without one
    raw, interim, processed = root / "raw", root / "interim", root / "runs"
    rows, run_reports = [], {}
    fits = syn.king_fits()
    cal = root / "calibration.json"
    pipeline.save_calibration(fits, cal, {"runs": ["cal_1", "cal_2", "cal_3"]})
    for rid, kw in (("f001", {}), ("f002", {"dead_wire": 4, "nan_burst": (1000, 1050), "direction": "counter"})):
        run_dir, _ = syn.write_forced_run(raw, rid, duration_s=RECORD_S, **kw)
        data = ingest.ingest_run(run_dir)
        ingest.write_interim(data, interim / f"{rid}.h5")
        p = pipeline.process_run(ingest.read_interim(interim / f"{rid}.h5"), fits, mean_radius_m=syn.R_MEAN)
        pipeline.write_processed(p, processed / f"{rid}.h5")
        rows.append(dict(data.run))
        run_reports[rid] = write_run_report(
            {"interim": interim / f"{rid}.h5", "calibration": cal, "processed": processed / f"{rid}.h5"},
            reports / "runs" / rid / "report.html",
            {},
        )
    rows.append(
        {
            "run_id": "s003",
            "kind": "stall",
            "distortion": "d19",
            "distortion_magnitude": 1.9,
            "distortion_extent_deg": 120.0,
            "screen_angle_deg": 0.0,
            "mean_flow": 0.48,
            "end_flow": 0.463,
            "flow_label": "ramp",
            "controller": "none",
            "excitation_harmonic": -1,
            "excitation_direction": "none",
            "duration_s": 20.0,
            "settle_s": 0.0,
        }
    )
    sheet = _run_sheet(rows, root / "runs.tsv")
    pd.DataFrame(
        [
            {
                "run_id": "f001",
                "kind": "forced",
                "status": "ok",
                "n_flags": 0,
                "dead_wires": "",
                "unusable": "",
                "flags": "",
            },
            {
                "run_id": "f002",
                "kind": "forced",
                "status": "flagged",
                "n_flags": 2,
                "dead_wires": "5",
                "unusable": "",
                "flags": "f002: hot-wire 4 found dead | f002: 50 samples at an ADC rail",
            },
            {
                "run_id": "s003",
                "kind": "stall",
                "status": "UNUSABLE",
                "n_flags": 0,
                "dead_wires": "",
                "unusable": "5 usable wires (< 7)",
                "flags": "",
            },
        ]
    ).to_csv(reports / "tables" / "data_quality.csv", index=False)
    logs.mkdir(parents=True, exist_ok=True)
    (logs / "processing").mkdir(exist_ok=True)
    (logs / "processing" / "batch_1.log").write_text("\n".join(LOG_LINES) + "\n")
    (logs / "model.log").write_text("INFO nothing to report\n")

    recovery = render_recovery_page(recovery_result(), reports / "processing" / "recovery.html")
    index = build_index(
        root / "report" / "catalog",
        reports,
        reports / "index.html",
        campaign={"name": "fixture", "kind": "simulated", "raw": str(raw)},
        run_sheet=root / "runs.tsv",
        logs_dir=logs,
        config={"processing": {"spectra": {"nperseg": 2048}}},
        repo=REPO,
    )
    return Pages(reports=reports, index=index, run_reports=run_reports, recovery=recovery, logs=logs, sheet=sheet)
