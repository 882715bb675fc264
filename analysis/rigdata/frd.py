"""FRD: frequency-response data — the one class and file format shared by measurement and identification.

Written by the measurement processing (``data/processed/<campaign>/frd/<opset>.npz``), the identification's
model-generated data and any user; read by the identification (:mod:`analysis.sysid`), the figures and the
ground-truth report. Documented in ``docs/frd-format.md``.

NPZ (``numpy.savez``) keys:

``frequency``      float, shape (n_freq,)  rotor frequencies, strictly increasing, may be negative
``response``       complex, shape (n_out, n_in, n_freq)  complex-harmonic transfer functions ``[output, input, freq]``
``std``            float, like ``response`` (optional)  STD of the complex estimate, ``E|g_meas - g|^2 = std^2``
``conjugate``      complex, like ``response`` (optional)  the conjugate-input channels ``g_{y u*}`` (Eq. C.5)
``conjugate_std``  float, like ``response`` (optional)
``separable``      bool, like ``response`` (optional)  False where the point contains other inputs' contribution
``direct``, ``direct_std``  (optional) closed loop: the direct (biased) H1 estimate beside the indirect one
``metadata``       str (optional)  a JSON object (operating point, distortion, ``harmonics``, ``flags``, provenance)

``NaN`` in ``response`` (and ``std``) marks a channel/frequency that was not measured (e.g. only one AGV harmonic
was excited at that frequency); :meth:`FRD.channel` returns the measured points of a channel. Extra keys are
ignored by the reader.

CSV: columns ``frequency, re, im[, std]`` for a SISO response, or ``frequency`` followed by
``re_<o>_<i>, im_<o>_<i>[, std_<o>_<i>]`` per channel. Lines starting with ``#`` are comments.
"""

from __future__ import annotations

import json
import os
import re
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["FRD", "plain", "read_frd", "write_frd"]


def _frequency(frequency) -> np.ndarray:
    w = np.asarray(frequency)
    if w.ndim != 1:
        raise ValueError(f"frequency: expected a 1-D array of frequencies, got shape {w.shape}")
    if np.iscomplexobj(w):
        raise ValueError("frequency: expected real frequencies (rotor frequencies, s = i*omega), got complex values")
    w = w.astype(float)
    if not np.all(np.isfinite(w)):
        raise ValueError(f"frequency: expected finite values, got {int(np.sum(~np.isfinite(w)))} NaN/inf entries")
    dw = np.diff(w)
    if np.any(dw <= 0):
        k = int(np.flatnonzero(dw <= 0)[0])
        what = "distinct" if dw[k] == 0 else "strictly increasing"
        raise ValueError(f"frequency: expected {what} frequencies, got {w[k + 1]!r} after {w[k]!r} at index {k + 1}")
    return w


def _array3(values, n_freq: int, name: str, dtype) -> np.ndarray:
    a = np.asarray(values)
    if a.ndim == 1:
        a = a[None, None, :]
    elif a.ndim == 2:
        a = a[:, None, :]
    if a.ndim != 3 or a.shape[-1] != n_freq:
        raise ValueError(
            f"{name}: expected shape (n_freq,), (n_out, n_freq) or (n_out, n_in, n_freq) with "
            f"n_freq = {n_freq} (frequency on the last axis), got {np.shape(values)}"
        )
    if not np.issubdtype(a.dtype, np.number) and a.dtype != bool:
        raise ValueError(f"{name}: expected numeric values, got dtype {a.dtype}")
    return a.astype(dtype)


@dataclass
class FRD:
    """Frequency-response data set.

    Attributes
    ----------
    frequency : ndarray, shape (n_freq,)
        Rotor frequencies (signed; positive = co-rotating wave), strictly increasing.
    response : complex ndarray, shape (n_out, n_in, n_freq)
        ``g_pq``; NaN where not measured (a 1-D or 2-D array is taken as SISO / one input).
    std : ndarray or None, shape like ``response``
        Complex (total) standard deviation; non-negative where ``response`` is measured (NaN: not estimated;
        the fitters require positive values and say so).
    metadata : dict
        JSON-serialisable (operating point, ``harmonics`` of rows/columns, provenance).
    conjugate, conjugate_std : ndarray or None, shape like ``response``
        Measurement FRDs: the conjugate-input channels ``g_{y u*}`` (Eq. C.5) and their STD.
    separable : bool ndarray or None, shape like ``response``
    flags : list of str
        What the estimator flagged (stored in ``metadata["flags"]`` in the file).
    direct, direct_std : ndarray or None
        Closed loop: the direct (biased) H1 estimate.
    """

    frequency: np.ndarray
    response: np.ndarray
    std: np.ndarray | None = None
    metadata: dict = field(default_factory=dict)
    conjugate: np.ndarray | None = None
    conjugate_std: np.ndarray | None = None
    separable: np.ndarray | None = None
    flags: list = field(default_factory=list)
    direct: np.ndarray | None = None
    direct_std: np.ndarray | None = None

    def __post_init__(self):
        self.frequency = _frequency(self.frequency)
        n = self.frequency.size
        g = _array3(self.response, n, "response", complex)
        self.response = g
        missing = ~np.isfinite(g)
        self.response = np.where(missing, np.nan + 0j, g)
        if self.std is not None:
            sd = np.asarray(self.std, float)
            sd = sd if sd.ndim == 3 else np.broadcast_to(sd, g.shape)
            if sd.shape != g.shape:
                raise ValueError(f"std: expected shape {g.shape} like response, got {sd.shape}")
            bad = ~missing & ((sd < 0) | np.isinf(sd))
            if np.any(bad):
                raise ValueError(
                    f"std: expected non-negative finite values (or NaN: not estimated) where response is "
                    f"measured, got {int(bad.sum())} negative or infinite"
                )
            self.std = np.where(missing, np.nan, sd)
        for name in ("conjugate", "conjugate_std", "direct", "direct_std", "separable"):
            v = getattr(self, name)
            if v is not None:
                dtype = complex if name in ("conjugate", "direct") else (bool if name == "separable" else float)
                a = _array3(v, n, name, dtype)
                if a.shape != g.shape:
                    raise ValueError(f"{name}: expected shape {g.shape} like response, got {a.shape}")
                setattr(self, name, a)
        if not isinstance(self.metadata, dict):
            raise ValueError(f"metadata: expected a dict, got {type(self.metadata).__name__}")
        self.flags = [_flag(f) for f in (self.flags or self.metadata.get("flags", []))]

    @property
    def shape(self) -> tuple[int, int]:
        """``(n_out, n_in)``."""
        return tuple(self.response.shape[:2])

    def channel(self, output: int, input: int):
        """Measured points of channel ``(output, input)``: ``(frequency, response, std or None)``, 1-D arrays.

        Parameters
        ----------
        output, input : int
            Row and column of the channel ``g_pq`` (0-based indices into ``response[output, input, :]``; their
            harmonics are in ``metadata["harmonics"]``).

        Returns
        -------
        frequency : ndarray, shape (n_measured,)
            Rotor frequencies of the measured (finite) points.
        response : complex ndarray, shape (n_measured,)
            ``g_pq`` at those frequencies.
        std : ndarray, shape (n_measured,), or None
            Its standard deviation, ``None`` if the FRD has no ``std``.

        Raises
        ------
        ValueError
            ``(output, input)`` outside ``shape``.
        """
        n_out, n_in = self.shape
        if not (0 <= output < n_out and 0 <= input < n_in):
            raise ValueError(
                f"output/input: expected a channel within (0..{n_out - 1}, 0..{n_in - 1}), got ({output}, {input})"
            )
        g = self.response[output, input]
        ok = np.isfinite(g)
        sd = None if self.std is None else self.std[output, input][ok]
        return self.frequency[ok], g[ok], sd


_NUMPY_REPR = re.compile(r"\bnp\.(?:float|int|uint|complex|bool|str)\w*\(([^()]*)\)|\bnp\.(True|False)_")


def plain(value):
    """``value`` with numpy scalars and arrays as Python numbers and lists (recursively), tuples as lists, and
    numpy reprs inside strings (``np.float64(0.5)``, ``np.True_``) as their plain text (``0.5``, ``True``): what
    the FRD metadata and flags hold when written or read back.

    Parameters
    ----------
    value : object
        A string, numpy scalar or array, dict, list or tuple (nested), or any other value (returned as is).

    Returns
    -------
    object
        The plain value: str, Python number or bool, list, dict with string keys, or ``value`` unchanged.
    """
    if isinstance(value, str):
        return _NUMPY_REPR.sub(lambda m: m.group(1) if m.group(1) is not None else m.group(2), value)
    if isinstance(value, np.generic):
        return plain(value.item())
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, dict):
        return {str(plain(k)) if not isinstance(k, str) else plain(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return value


def _flag(f) -> str:
    """One flag as text without numpy reprs (a non-string flag through :func:`plain`)."""
    return plain(f) if isinstance(f, str) else plain(str(plain(f)))


_OPTIONAL = ("std", "conjugate", "conjugate_std", "separable", "direct", "direct_std")


def read_frd(path: str | os.PathLike) -> FRD:
    """Read an FRD file (``.npz`` or ``.csv``); validation errors name the file and the offending key/column.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.npz`` (keys in the module docstring) or ``.csv`` (SISO ``frequency, re, im[, std]`` or per channel
        ``re_<o>_<i>, im_<o>_<i>[, std_<o>_<i>]``) file.

    Returns
    -------
    FRD
        The data set; a CSV's metadata is ``{"source": <file name>}``.

    Raises
    ------
    ValueError
        No such file, a directory, another suffix, or contents that do not validate.
    """
    path = Path(path)
    if not path.exists():
        raise ValueError(f"path: expected an existing FRD file, got {str(path)!r}")
    if path.is_dir():
        raise ValueError(f"path: expected an FRD file, got the directory {str(path)!r}")
    if path.suffix.lower() == ".npz":
        return _read_npz(path)
    if path.suffix.lower() == ".csv":
        return _read_csv(path)
    raise ValueError(f"path: expected a .npz or .csv FRD file, got suffix {path.suffix!r}")


def _read_npz(path: Path) -> FRD:
    """An NPZ FRD; never unpickles (object arrays are refused, numpy's advice to load them is not repeated)."""
    if not zipfile.is_zipfile(path):
        with open(path, "rb") as fh:
            head = fh.read(64)
        what = (
            "a single .npy array (numpy.save)"
            if head.startswith(b"\x93NUMPY")
            else "text (a CSV FRD needs the suffix .csv)"
            if head and _is_text(head)
            else "not a zip archive"
        )
        raise ValueError(f"{path.name}: not an NPZ archive (numpy.savez, a zip of .npy arrays): the file is {what}")
    try:
        z = np.load(path, allow_pickle=False)
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{path.name}: not a readable NPZ archive (numpy.savez): {exc}") from None
    try:
        with z:
            keys = set(z.files)
            for k in ("frequency", "response"):
                if k not in keys:
                    raise ValueError(f"{path.name}: expected key {k!r} in the FRD file, got keys {sorted(keys)}")
            meta = {}
            if "metadata" in keys:
                try:
                    meta = json.loads(str(z["metadata"]))
                except ValueError as exc:  # JSONDecodeError, or an object (pickled) array
                    got = _no_pickle(exc) if "pickle" in str(exc).lower() else f"unparsable text ({exc})"
                    raise ValueError(f"{path.name}: metadata: expected a JSON string, got {got}") from None
            arrays = {}
            for k in ("frequency", "response", *_OPTIONAL):
                if k in keys:
                    try:
                        arrays[k] = z[k]
                    except ValueError as exc:  # an object (pickled) array, a broken .npy member
                        raise ValueError(f"{path.name}: {k}: expected a numeric array, got {_no_pickle(exc)}") from None
    except (OSError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{path.name}: not a readable NPZ archive (numpy.savez): {exc}") from None
    try:
        return FRD(arrays.pop("frequency"), arrays.pop("response"), metadata=plain(meta), **arrays)
    except ValueError as exc:
        raise ValueError(f"{path.name}: {exc}") from None


def _is_text(head: bytes) -> bool:
    try:
        head.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return all(32 <= b < 127 or b in b"\t\r\n" for b in head)


def _no_pickle(exc) -> str:
    """numpy's message without its advice to load pickles (never followed here)."""
    text = str(exc)
    return (
        "an object array (pickled data, never loaded)" if "pickle" in text.lower() else f"an unreadable array ({text})"
    )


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
    """Write an FRD as NPZ atomically (keys in the module docstring; ``flags`` go into the metadata).

    Parameters
    ----------
    path : str or os.PathLike
        The ``.npz`` file (``data/processed/<campaign>/frd/<opset>.npz``).
    frd : FRD
        The data set; its optional arrays are written when not ``None``, its metadata as plain JSON
        (:func:`plain`).

    Returns
    -------
    Path
        ``path``.
    """
    from analysis.report.io import atomic_path

    path = Path(path)
    meta = plain(dict(frd.metadata))
    if frd.flags:
        meta["flags"] = [_flag(f) for f in frd.flags]
    arrays = {
        "frequency": frd.frequency,
        "response": frd.response,
        "metadata": json.dumps(meta, default=lambda o: plain(str(o))),
    }
    for k in _OPTIONAL:
        v = getattr(frd, k)
        if v is not None:
            arrays[k] = v
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)
    return path
