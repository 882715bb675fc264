"""Rig simulator and raw log formats of the MIT three-stage compressor rig (thesis Chapter 2).

* :mod:`analysis.rigdata.formats` — the raw files (hot-wire, AGV-encoder, Scanivalve logs, manifests, run
  sheets): readers that validate every file, and the simulator's writers.
* :mod:`analysis.rig.instruments` — instrument models (King's law, Bessel filters, ADC, servos, ports).
* :mod:`analysis.rig.dynamics` — exact discretization of the extended model; the stalled characteristic.
* :mod:`analysis.rig.simulator` — one run → raw files + ground truth (``data/truth``).
* :mod:`analysis.rig.campaign` — the thesis programme as run sheets (``ci`` and ``thesis`` sizes).
* :mod:`analysis.rig.cli` — ``stallscope simulate ...``.
"""
