"""steady._channel_values against pandas (the reference implementation): the channels of a prefix, by name."""

import numpy as np
import pandas as pd
import pytest

from analysis.processing import steady as st


def _pandas(scan, prefix):
    t = scan["table"]
    return t[t["channel"].str.startswith(prefix)].sort_values("channel")["pressure_Pa"].to_numpy(float)


@pytest.mark.parametrize("dtype", [object, "str"])
def test_channel_values_are_pandas_rows_sorted_by_name(dtype):
    rng = np.random.default_rng(3)
    names = (
        [f"upstream_static_{i:02d}" for i in range(1, 13)]
        + [f"pitot_total_{i}" for i in range(1, 9)]
        + [f"pitot_static_{i}" for i in range(1, 9)]
        + ["orifice_dp", "screen_total_1", "screen_total_2", "screen_static_1", "upstream_static_x"]
    )
    order = rng.permutation(len(names))
    table = pd.DataFrame(
        {
            "port": np.arange(len(names)),
            "channel": pd.Series(np.array(names, dtype=object)[order], dtype=dtype),
            "pressure_Pa": rng.normal(size=len(names)),
        }
    )
    scan = {"table": table}
    for prefix in ("upstream_static_", "pitot_total_", "pitot_static_", "screen_total_", "screen_static_", "none_"):
        got = st._channel_values(scan, prefix)
        np.testing.assert_array_equal(got, _pandas(scan, prefix))
    assert st._channel_values(scan, "pitot_total_").size == 8 and st._channel_values(scan, "none_").size == 0
