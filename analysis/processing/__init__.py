"""Measurement processing (thesis Chapter 4, §5.3 and Appendix C): from raw rig logs to measured figures.

One module per stage; the Snakemake rules in ``workflow/rules/processing.smk`` only call these.

=====================  =====================================================================
module                 stage
=====================  =====================================================================
``ingest``             validate raw logs, align clocks, physical units, rotor speed -> interim HDF5
``calibration``        §2.4.1 screen-rotation alignment and King's law per hot-wire
``steady``             profiles at x_m (Figs 4.1-4.3, 4.6), speed lines (4.7, 4.8), Table 4.1
``harmonics``          spatial DFT into complex harmonics c_n + i s_n (Figs 4.10, 4.12-4.14)
``spectra``            two-sided Welch PSDs and SNR (Figs 4.15-4.17, 5.3, 5.4)
``transfer``           sine-correlation transfer functions, App. C (Figs 4.18-4.26, 5.6, C.4)
``run_report``         one HTML page per run
=====================  =====================================================================

Conventions: complex harmonics ``c_n + i s_n`` (Eq. 3.75), positive frequency = wave co-rotating with
the rotor; frequencies in rotor frequencies (multiples of the measured shaft frequency); nondimensional
time ``tau = 2 pi f_rotor t``; frequency responses indexed ``[output, input, frequency]``.
"""

from __future__ import annotations

__all__ = ["ProcessingError", "ProcessingWarning"]


class ProcessingError(ValueError):
    """A measurement cannot be processed into a correct result (the workflow must fail)."""


class ProcessingWarning(UserWarning):
    """A measurement was processed but something is flagged (dead wire, NaN burst, out of range...)."""
