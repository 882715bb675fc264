"""The truth of table E.1 read from the one group it needs: the same dict as the full reader of the truth tree.

Independent expectation: :func:`analysis.rigdata.truth.read_truth` (the whole file) on files written by
:func:`analysis.rigdata.truth.write_truth`, including a file whose group is not plain datasets.
"""

from analysis.rigdata.truth import read_truth, write_truth
from analysis.sysid.validation import _uniform_flow_group, uniform_flow_truth

XI = {"mu_r": 0.58, "mu_s": 0.68, "tau_f": 1.53, "k_t": 6.546120416478045}


def _tree(xi):
    return {
        "operating_point": {"mean_flow": 0.47},
        "record": {"time": ([0.0, 0.1, 0.2], "s"), "channels": ["p1", "p2"]},
        "uniform_flow_parameters": dict(xi),
        "conditions": {"note": "seeded"},
    }


def test_the_group_is_read_as_the_whole_file_reads_it(tmp_path):
    a = write_truth(tmp_path / "a" / "truth.h5", _tree(XI))
    full = read_truth(a)["uniform_flow_parameters"]
    part = _uniform_flow_group(a)
    assert {k: float(v) for k, v in part.items()} == {k: float(v) for k, v in full.items()} == XI
    b = write_truth(tmp_path / "b" / "truth.h5", {"record": {"x": [1.0]}})
    assert _uniform_flow_group(b) is None and read_truth(b).get("uniform_flow_parameters") is None
    nested = write_truth(tmp_path / "c" / "truth.h5", {"uniform_flow_parameters": {"mu_r": 0.5, "sub": {"x": 1.0}}})
    assert _uniform_flow_group(nested) == read_truth(nested)["uniform_flow_parameters"]  # left to read_truth
    assert uniform_flow_truth([a, a]) == XI
