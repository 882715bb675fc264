"""Ground-truth tree ``<simulated_dir>/<campaign>/truth/<run_id>/truth.h5`` (+ ``truth.yaml`` summary).

Written by the simulator only; read only by tests and the ground-truth report — never by the analysis
(the analysis must recover these numbers from the raw logs). Nested dicts become HDF5 groups, arrays
datasets (each with a ``unit`` attribute when given as ``(array, unit)``), scalars and strings become
datasets too. Deterministic (no timestamps, fixed order).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from analysis.rigdata.formats import _h5_create, _plain, _yaml_text

__all__ = ["write_truth", "read_truth"]


def write_truth(path, tree: dict, summary: dict | None = None) -> Path:
    """Write a nested dict as HDF5. Leaves: array/scalar/str, or ``(value, unit)`` tuples.

    Parameters
    ----------
    path : str or Path
        The HDF5 file (``.../truth/<run_id>/truth.h5``); its folder is created.
    tree : dict
        Nested dict: a dict becomes a group (insertion order kept), a leaf a dataset with attribute ``unit``
        (the string of a ``(value, unit)`` tuple, else ``"none"``); strings and lists of strings are stored as
        bytes.
    summary : dict, optional
        Written as ``truth.yaml`` beside ``path`` (numpy values made plain, keys in the given order).

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with _h5_create(path) as f:
        f.attrs["format"] = "stallscope-truth"
        f.attrs["note"] = "simulator ground truth; never read by the analysis"
        _write_group(f, tree)
    if summary is not None:
        (path.parent / "truth.yaml").write_text(_yaml_text(_plain(summary)))
    return path


def _write_group(g, tree):
    for key, value in tree.items():
        if isinstance(value, dict):
            _write_group(g.create_group(key, track_order=True), value)
            continue
        unit = "none"
        if isinstance(value, tuple) and len(value) == 2 and isinstance(value[1], str):
            value, unit = value
        if isinstance(value, str):
            data = value.encode()
        elif isinstance(value, (list, tuple)) and value and isinstance(value[0], str):
            data = np.array([v.encode() for v in value])
        else:
            data = np.asarray(value)
        d = g.create_dataset(key, data=data, track_times=False)
        d.attrs["unit"] = unit


def read_truth(path) -> dict:
    """Read a truth file back into a nested dict of numpy arrays / python scalars / strings.

    Parameters
    ----------
    path : str or Path
        A ``truth.h5`` of :func:`write_truth`.

    Returns
    -------
    dict
        Groups as nested dicts, datasets as arrays or numpy scalars, byte strings decoded (a byte-string array
        as a list of str); the ``unit`` attributes are not returned.
    """
    import h5py

    def walk(g):
        out = {}
        for k, v in g.items():
            if isinstance(v, h5py.Group):
                out[k] = walk(v)
            else:
                x = v[()]
                if isinstance(x, bytes):
                    x = x.decode()
                elif isinstance(x, np.ndarray) and x.dtype.kind == "S":
                    x = [s.decode() for s in x]
                out[k] = x
        return out

    with h5py.File(path, "r") as f:
        return walk(f)
