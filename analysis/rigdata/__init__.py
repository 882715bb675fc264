"""The rig's data, shared by the simulator (writer) and the measurement side (reader) — owned by neither.

* :mod:`analysis.rigdata.formats` — the raw files (hot-wire, AGV-encoder, Scanivalve logs, manifests, run
  sheets): readers that validate every file (form and sense), and the deterministic writers.
* :mod:`analysis.rigdata.description` — the rig description (``config/rigs/*.yaml``: probe layout, stations,
  anti-alias filters, vane sectors, Scanivalve port map).
* :mod:`analysis.rigdata.truth` — the simulator's ground-truth files; read only by validation/recovery code
  and tests (the import rule in ``tests/test_import_rules.py`` enforces it).

Import direction: ``rigdata`` imports only :mod:`analysis.fourier`; ``rig`` (simulator) and
``processing``/``sysid`` (measurement) import ``rigdata``, never each other.
"""
