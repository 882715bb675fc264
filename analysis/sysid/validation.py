"""The simulator's ground truth as the sysid products compare with it (never used by a fit).

The only sysid module that reads :mod:`analysis.rigdata.truth` (``tests/test_import_rules.py``).
"""

from __future__ import annotations

from analysis.rigdata.truth import read_truth

__all__ = ["uniform_flow_truth"]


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
        group = read_truth(p).get("uniform_flow_parameters")
        if group is None:
            return None
        truths.append({k: float(v) for k, v in group.items()})
    if not truths or any(t != truths[0] for t in truths):
        return None
    return truths[0]
