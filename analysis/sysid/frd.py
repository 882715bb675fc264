"""FRD format: frequency-response data files shared by measurement processing and system identification.

NPZ (``numpy.savez``), documented in ``docs/frd-format.md``:

``frequency``  float, shape (n_freq,)  rotor frequencies, strictly increasing, may be negative
``response``   complex, shape (n_out, n_in, n_freq)  complex-harmonic transfer functions, ``[output, input, freq]``
``std``        float, same shape as ``response`` (optional)  STD of the complex estimate, ``E|g_meas - g|^2 = std^2``
``metadata``   str (optional)  a JSON object (operating point, distortion, harmonics, units, provenance)

``NaN`` in ``response`` (and ``std``) marks a channel/frequency that was not measured (e.g. only one AGV
harmonic was excited at that frequency); :meth:`FRD.channel` returns the measured points of a channel.

CSV: columns ``frequency, re, im[, std]`` for a SISO response, or ``frequency`` followed by
``re_<o>_<i>, im_<o>_<i>[, std_<o>_<i>]`` per channel. Lines starting with ``#`` are comments.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from analysis.sysid import _validate as V


@dataclass
class FRD:
    """Frequency-response data set.

    Attributes
    ----------
    frequency : ndarray, shape (n_freq,)
        Rotor frequencies.
    response : ndarray, shape (n_out, n_in, n_freq), complex
    std : ndarray or None, shape like ``response``
    metadata : dict
    """

    frequency: np.ndarray
    response: np.ndarray
    std: np.ndarray | None = None
    metadata: dict = field(default_factory=dict)

    def __post_init__(self):
        self.frequency = V.frequency_vector(self.frequency, "frequency")
        g = np.asarray(self.response)
        missing = ~np.isfinite(g)
        g = np.where(missing, 0, g)
        self.response, _ = V.response_array(g, self.frequency.size, "response")
        missing = np.broadcast_to(missing.reshape(missing.shape if missing.ndim == 3 else self.response.shape),
                                  self.response.shape)
        self.response = np.where(missing, np.nan + 0j, self.response)
        if self.std is not None:
            sd = np.asarray(self.std, float)
            sd = np.broadcast_to(sd, self.response.shape) if sd.ndim != 3 else sd
            if sd.shape != self.response.shape:
                raise ValueError(f"std: expected shape {self.response.shape} like response, got {sd.shape}")
            bad = ~missing & ~(np.isfinite(sd) & (sd > 0))
            if np.any(bad):
                raise ValueError(f"std: expected positive finite values where response is measured, got {int(bad.sum())} others")
            self.std = np.where(missing, np.nan, sd)
        if not isinstance(self.metadata, dict):
            raise ValueError(f"metadata: expected a dict, got {type(self.metadata).__name__}")

    @property
    def shape(self) -> tuple[int, int]:
        return tuple(self.response.shape[:2])

    def channel(self, output: int, input: int):
        """Measured points of channel ``(output, input)``: ``(frequency, response, std or None)``, 1-D arrays."""
        n_out, n_in = self.shape
        if not (0 <= output < n_out and 0 <= input < n_in):
            raise ValueError(f"output/input: expected a channel within {self.shape}, got ({output}, {input})")
        g = self.response[output, input]
        ok = np.isfinite(g)
        sd = None if self.std is None else self.std[output, input][ok]
        return self.frequency[ok], g[ok], sd


def read_frd(path: str | os.PathLike) -> FRD:
    """Read an FRD file (``.npz`` or ``.csv``); validation errors name the offending key/column."""
    path = Path(path)
    if not path.exists():
        raise ValueError(f"path: expected an existing FRD file, got {str(path)!r}")
    if path.suffix.lower() == ".npz":
        with np.load(path, allow_pickle=False) as z:
            keys = set(z.files)
            for k in ("frequency", "response"):
                if k not in keys:
                    raise ValueError(f"{path.name}: expected key {k!r} in the FRD file, got keys {sorted(keys)}")
            meta = {}
            if "metadata" in keys:
                try:
                    meta = json.loads(str(z["metadata"]))
                except json.JSONDecodeError as exc:
                    raise ValueError(f"{path.name}: metadata: expected a JSON string, got unparsable text ({exc})") from None
            return FRD(z["frequency"], z["response"], z["std"] if "std" in keys else None, meta)
    if path.suffix.lower() == ".csv":
        return _read_csv(path)
    raise ValueError(f"path: expected a .npz or .csv FRD file, got suffix {path.suffix!r}")


def _read_csv(path: Path) -> FRD:
    import pandas as pd

    df = pd.read_csv(path, comment="#")
    cols = [c.strip() for c in df.columns]
    df.columns = cols
    if "frequency" not in cols:
        raise ValueError(f"{path.name}: expected a 'frequency' column, got columns {cols}")
    f = df["frequency"].to_numpy(float)
    if "re" in cols and "im" in cols:
        g = (df["re"].to_numpy(float) + 1j * df["im"].to_numpy(float))[None, None, :]
        sd = df["std"].to_numpy(float)[None, None, :] if "std" in cols else None
        return FRD(f, g, sd, {"source": path.name})
    chans = sorted({tuple(map(int, m.groups())) for c in cols if (m := re.fullmatch(r"re_(\d+)_(\d+)", c))})
    if not chans:
        raise ValueError(f"{path.name}: expected columns re, im (SISO) or re_<o>_<i>, im_<o>_<i>, got {cols}")
    n_out = max(o for o, _ in chans) + 1
    n_in = max(i for _, i in chans) + 1
    g = np.zeros((n_out, n_in, f.size), complex)
    has_std = all(f"std_{o}_{i}" in cols for o, i in chans)
    sd = np.ones(g.shape) if has_std else None
    for o, i in chans:
        if f"im_{o}_{i}" not in cols:
            raise ValueError(f"{path.name}: expected column im_{o}_{i} next to re_{o}_{i}, got columns {cols}")
        g[o, i] = df[f"re_{o}_{i}"].to_numpy(float) + 1j * df[f"im_{o}_{i}"].to_numpy(float)
        if has_std:
            sd[o, i] = df[f"std_{o}_{i}"].to_numpy(float)
    if len(chans) != n_out * n_in:
        raise ValueError(f"{path.name}: expected all {n_out}x{n_in} channels re_<o>_<i>/im_<o>_<i>, got {len(chans)}")
    return FRD(f, g, sd, {"source": path.name})


def write_frd(path: str | os.PathLike, frd: FRD) -> Path:
    """Write an FRD as NPZ atomically (see module docstring for the keys)."""
    from analysis.report.io import atomic_path

    path = Path(path)
    arrays = {"frequency": frd.frequency, "response": frd.response, "metadata": json.dumps(frd.metadata)}
    if frd.std is not None:
        arrays["std"] = frd.std
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)
    return path
