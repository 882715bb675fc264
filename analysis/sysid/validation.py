"""The simulator's ground truth as the sysid products compare with it (never used by a fit).

The only sysid module that reads :mod:`analysis.rigdata.truth` (``tests/test_import_rules.py``).
"""

from __future__ import annotations

from analysis.rigdata.truth import read_truth

__all__ = ["uniform_flow_truth"]

#: the group of a truth file (:func:`analysis.rigdata.truth.write_truth`) that holds the uniform-flow parameters
GROUP = "uniform_flow_parameters"


def uniform_flow_truth(paths) -> dict | None:
    """The uniform-flow parameters ``xi`` of the compressor actually simulated, from the runs' truth files.

    Parameters
    ----------
    paths : iterable of path
        ``truth.h5`` files of the runs of one operating-point set (group ``uniform_flow_parameters``).

    Returns
    -------
    dict or None
        ``{name: value}`` (nondimensional, table E.1's parameters) if every file carries the group and all
        agree; None if there are no files (a recorded campaign), a file lacks the group, or the runs disagree.
    """
    truths = []
    for p in paths:
        group = _uniform_flow_group(p)
        if group is None:
            return None
        truths.append({k: float(v) for k, v in group.items()})
    if not truths or any(t != truths[0] for t in truths):
        return None
    return truths[0]


def _uniform_flow_group(path) -> dict | None:
    """The group ``uniform_flow_parameters`` of one truth file as :func:`~analysis.rigdata.truth.read_truth` reads
    it (``{name: value}``, None if absent), reading that group's datasets only (a run's truth file holds much more:
    instruments, records, excitation); anything but a group of plain datasets is left to ``read_truth`` itself."""
    import h5py

    with h5py.File(path, "r") as f:
        if GROUP not in f:
            return None
        group = f[GROUP]
        if isinstance(group, h5py.Group) and all(isinstance(v, h5py.Dataset) for v in group.values()):
            out = {}
            for k, v in group.items():
                x = v[()]
                out[k] = x.decode() if isinstance(x, bytes) else x
            return out
    return read_truth(path).get(GROUP)
