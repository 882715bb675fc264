"""A job's memo of the model's exact repeats: the same steady solve, linearization or eigenproblem done again.

The Chapter 3 figures and tables, and the Chapter 5 searches, solve the same operating points more than once: the
stall point of a distortion is searched by the speed lines, by the interpretation choices' baseline and by the
harmonic-convergence ladder; the figures at a stall point (Figs. 3.3-3.6, 4.10) all linearize the model there from
a cold start; every stall search solves its first points (the top of the flow range cold, one step below warm from
it) as every other search of the same plant does; Brent's method asks again for the end of the bracket the search
stopped at. Inside :func:`memoised` (a fat job: ``model_products``, ``control_products``, ``control_table_5_2``)
such a repeat returns what the first computation returned:

* :func:`analysis.model.steady.solve_steady_state` by its inputs (the compressor and distortion by value, the mean
  flow, the numerics, and the warm start by the values it reads: mean flow, plenum pressure, flow and rotor-loss
  coefficients);
* :func:`analysis.model.linear.linearize` by the steady state it is given (the object: a repeated solve is the
  same object) and its options;
* the eigenvalues and eigenvectors of a state matrix (:meth:`LinearModel.eig`) by the matrix's bytes;
* :func:`analysis.model.stall.stall_point` by all its arguments;
* the zero-order-hold sampling of a plant in a loop (:func:`analysis.control.loop.sample`) by the plant object and
  the loop structure (a repeated solve returns the same plant object).

Each is a deterministic function of what its key holds, so a repeat gives the bits the computation would give:
the products do not change. Outside :func:`memoised` nothing is kept. Cached objects are shared: their users read
them and never write to them (the model's objects are not modified after construction).
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import inspect
from collections import OrderedDict
from typing import Callable, Iterator

import numpy as np

__all__ = ["memoised", "memoise", "active", "cached", "array_key", "key_of"]

#: entries kept per table (least recently used dropped first): steady states are small; a linear model with its
#: eigenvectors is ~0.4 MB at 16 perturbation harmonics, a sampled loop plant (Phi, Gamma, Cm) ~0.2 MB
_SIZES = {"steady": 4096, "linear": 128, "eig": 128, "stall": 256, "sample": 64}

_tables: dict[str, OrderedDict] | None = None


@contextlib.contextmanager
def memoised() -> Iterator[None]:
    """Keep the model's results for exact repeats while the block runs (nested blocks share the outer memo).

    Yields
    ------
    None
        Inside the block :func:`cached` keeps and returns results; on exit the memo is dropped.
    """
    global _tables
    outer = _tables
    if outer is None:
        _tables = {name: OrderedDict() for name in _SIZES}
    try:
        yield
    finally:
        _tables = outer


def active() -> bool:
    """Whether a :func:`memoised` block is running.

    Returns
    -------
    bool
        True inside :func:`memoised`: the callers then build their keys and use :func:`cached`.
    """
    return _tables is not None


def cached(table: str, key, compute: Callable[[], object]):
    """``compute()``, or the value it returned for ``key`` before in this :func:`memoised` block.

    Parameters
    ----------
    table : {"steady", "linear", "eig", "stall", "sample"}
        Which memo (each keeps its most recently used entries, :data:`_SIZES`).
    key : hashable
        Everything the result depends on.
    compute : callable
        Computes the result (not called on a hit; an exception is raised through and nothing is kept).

    Returns
    -------
    object
        The result (the same object on every hit).
    """
    if _tables is None:
        return compute()
    memo = _tables[table]
    if key in memo:
        memo.move_to_end(key)
        return memo[key]
    value = compute()
    memo[key] = value
    if len(memo) > _SIZES[table]:
        memo.popitem(last=False)
    return value


def array_key(*arrays) -> tuple:
    """A key of arrays by their dtype, shape and bytes (BLAKE2b digest).

    Parameters
    ----------
    *arrays : ndarray
        The arrays (any shape and dtype).

    Returns
    -------
    tuple
        ``(dtype, shape, ..., digest)``: equal for arrays of the same values bit for bit.
    """
    h = hashlib.blake2b(digest_size=20)
    meta = []
    for a in arrays:
        a = np.ascontiguousarray(a)
        meta.append((a.dtype.str, a.shape))
        h.update(a.data)
    return (*meta, h.digest())


class _Same:
    """An object as a key by identity (it is kept alive by the key): for values without a hash by value."""

    __slots__ = ("obj",)

    def __init__(self, obj):
        self.obj = obj

    def __hash__(self):
        return id(self.obj)

    def __eq__(self, other):
        return isinstance(other, _Same) and other.obj is self.obj


def key_of(value):
    """The key of one argument: arrays by their bytes, hashable values by type and value, others by identity.

    Parameters
    ----------
    value : object
        An argument of a memoised function.

    Returns
    -------
    hashable
        :func:`array_key` of an ndarray; ``(type, value)`` of a hashable value (a frozen dataclass such as
        ``Compressor`` or ``Distortion`` by its fields); else the object itself by identity (e.g. a
        ``SteadyState``: a repeated solve inside :func:`memoised` returns the same object).
    """
    if isinstance(value, np.ndarray):
        return array_key(value)
    try:
        hash(value)
    except TypeError:
        return _Same(value)
    return (type(value), value)


def memoise(table: str):
    """Decorator: inside :func:`memoised`, a call with the same arguments (:func:`key_of` each, defaults filled)
    returns the result of the first call; outside, the function is called as it is.

    Parameters
    ----------
    table : str
        The memo the results go to (a key of :data:`_SIZES`).

    Returns
    -------
    callable
        The decorator.
    """

    def wrap(func):
        signature = inspect.signature(func)

        @functools.wraps(func)
        def memoised_call(*args, **kwargs):
            if _tables is None:
                return func(*args, **kwargs)
            bound = signature.bind(*args, **kwargs)
            bound.apply_defaults()
            key = (func.__qualname__, *((name, key_of(v)) for name, v in bound.arguments.items()))
            return cached(table, key, lambda: func(*args, **kwargs))

        return memoised_call

    return wrap
