"""stallscope analysis package: the science of the pipeline.

Conventions used everywhere (written down once, here and in docs/ARCHITECTURE.md):

* Real Fourier coefficient vectors use the thesis layout ``[f0, c1, s1, c2, s2, ...]`` (Eq. 3.2) for
  ``f(theta) = f0 + sum_n c_n cos(n theta) + s_n sin(n theta)``, theta positive in the direction of
  rotor rotation.
* Complex harmonics follow thesis Eq. 3.75: ``f_n = c_n + i s_n``. ``D_theta`` acts on them as
  multiplication by ``-i n``. A wave ``f_n ~ exp(+i omega tau)`` (positive frequency) travels WITH the
  rotor. numpy's FFT convention gives the complex conjugate; use :mod:`analysis.fourier`, never raw FFTs.
* Time is nondimensional, ``tau = t u_w / r``; frequencies are in rotor frequencies (omega_r = 1).
"""

__version__ = "0.1.0"
