"""Bad input raises ValueError naming the argument."""

import numpy as np
import pytest

from analysis.sysid import fit_frd, select_order

W = np.linspace(0.1, 2, 20)
G = 1 / (1j * W + 1)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(frequency=W[::-1]), "frequency: expected strictly increasing"),
        (dict(frequency=np.r_[W[:5], W[4:19]]), "frequency: expected distinct"),
        (dict(frequency=np.r_[np.nan, W[1:]]), "frequency: expected finite"),
        (dict(frequency=W.reshape(4, 5)), "frequency: expected a 1-D"),
        (dict(response=G[:-1]), "response: expected last axis"),
        (dict(response=np.r_[G[:-1], np.nan]), "response: expected finite"),
        (dict(order=30), "order: expected a model the data can support"),
        (dict(order=0), "order: expected an integer >= 1"),
        (dict(order=2.5), "order: expected an integer"),
        (dict(weights=-np.ones(20)), "weights: expected strictly positive"),
        (dict(std=np.ones(7)), "std: expected shape"),
        (dict(basis="legendre"), "'basis' parameter"),
        (dict(criterion="l1"), "'criterion' parameter"),
    ],
)
def test_bad_input(kwargs, match):
    args = dict(frequency=W, response=G, order=1) | kwargs
    with pytest.raises(ValueError, match=match):
        fit_frd(args.pop("frequency"), args.pop("response"), args.pop("order"), **args)


def test_real_requires_nonnegative_frequencies():
    with pytest.raises(ValueError, match="frequency: expected non-negative"):
        fit_frd(np.linspace(-1, 1, 20), np.ones(20), 1, real=True)


def test_select_order_bad_holdout():
    with pytest.raises(ValueError, match="holdout"):
        select_order(W, G, [1], holdout=1)
