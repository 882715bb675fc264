import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment


def match_poles(true, found):
    """Index map true -> found (optimal assignment) and the max relative pole error."""
    C = np.abs(true[:, None] - found[None, :]) / np.abs(true[:, None])
    r, c = linear_sum_assignment(C)
    return c, float(C[r, c].max())


@pytest.fixture
def match():
    return match_poles
