"""The rig simulator's run kinds, one module each, sharing a :class:`~analysis.rig.runs.context.RigSetup`.

* :mod:`.context` — ``RigSetup`` (what every run of one simulator shares: rig, settings, compressor, the model's
  numerics, rates, sensor/vane angles, King's law, anti-alias filter, LQG designs) and ``RunContext`` (one run:
  row, random generator, start time, ambient conditions); the default ``simulation:`` settings.
* :mod:`.records` — the instruments' files: steady fields, Scanivalve scans, the hot-wire chain, the AGV log.
* :mod:`.signals` — process noise, excitation, once-per-revolution disturbance and rotor-locked modulation.
* :mod:`.loop` — the controllers and the sampled closed loop (servos, model, filters, one sample of delay).
* :mod:`.calibration`, :mod:`.steady`, :mod:`.dynamic` (noise and forced), :mod:`.stall` — one ``simulate(sim,
  ctx, run_dir) -> (files, truth, extra)`` per run kind; :class:`analysis.rig.simulator.Simulator` dispatches.
"""
