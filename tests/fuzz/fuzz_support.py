"""What every fuzzed binding call must satisfy, and the strategies that feed them.

A call may only raise ``ValueError`` or ``TypeError`` for bad input (``RuntimeError`` only
where a binding documents it for a call in the wrong state, passed as ``allowed``); a rejected
call leaves the object's observable state exactly as it was; every number it returns is
finite."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np
from hypothesis import strategies as st

CALLS = {"count": 0}
"""Binding calls made by the fuzz suite in this process."""

finite_floats = st.floats(allow_nan=False, allow_infinity=False)
"""Any finite float, from ±5e-324 to ±1.8e308."""

moderate_floats = st.floats(-1e3, 1e3, allow_nan=False)
"""Finite floats in a physical range."""

any_number = st.one_of(
    st.floats(),  # NaN and ±inf included
    st.integers(),  # huge and negative ints included
    st.integers(-(2**70), 2**70),
    st.booleans(),
)

junk = st.one_of(
    any_number,
    st.none(),
    st.text(max_size=4),
    st.binary(max_size=4),
    st.lists(st.floats(), max_size=3),
    st.dictionaries(st.text(max_size=2), st.floats(), max_size=2),
)
"""A value of any type a careless caller might pass."""


ANY_FLOAT = st.floats()
"""Any float, NaN and ±inf included."""


def vectors(length: int | None = None, elements: st.SearchStrategy = ANY_FLOAT):
    """Lists of floats (NaN and inf included) of ``length`` or of any length up to 6."""
    if length is None:
        return st.lists(elements, max_size=6)
    return st.lists(elements, min_size=length, max_size=length)


def arrays_like(length: int) -> st.SearchStrategy:
    """Mostly well-shaped vectors of ``length`` with any floats, sometimes a wrong shape or junk."""
    return st.one_of(
        vectors(length),
        vectors(length, finite_floats),
        vectors(length, moderate_floats),
        vectors(),
        st.lists(vectors(length), min_size=1, max_size=2),
        junk,
    )


def finite(value: Any) -> bool:
    """Whether every number in ``value`` (nested tuples, lists, arrays, dicts) is finite."""
    if value is None or isinstance(value, (bool, str, bytes)):
        return True
    if isinstance(value, (int, float)):
        return math.isfinite(value)
    if isinstance(value, np.ndarray):
        return value.dtype.kind not in "fc" or bool(np.all(np.isfinite(value)))
    if isinstance(value, dict):
        return all(finite(v) for v in value.values())
    if isinstance(value, Iterable):
        return all(finite(v) for v in value)
    return True


def check_call(
    call: Callable[[], Any],
    snapshot: Callable[[], Any] | None = None,
    allowed: tuple[type[BaseException], ...] = (),
) -> tuple[bool, Any]:
    """Runs ``call``: returns ``(True, result)`` after checking that the result is finite, or
    ``(False, error)`` after checking that it raised only ValueError/TypeError (or ``allowed``)
    and left ``snapshot()`` unchanged."""
    before = snapshot() if snapshot else None
    CALLS["count"] += 1
    try:
        result = call()
    except (ValueError, TypeError, *allowed) as error:
        if snapshot is not None:
            assert same(snapshot(), before), f"state changed by a rejected call: {error}"
        return False, error
    assert finite(result), f"non-finite output {result!r}"
    return True, result


def same(a: Any, b: Any) -> bool:
    """Exact equality of snapshots (arrays compared element-wise, NaN never expected)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return bool(np.array_equal(np.asarray(a), np.asarray(b)))
    if isinstance(a, (tuple, list)) and isinstance(b, (tuple, list)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    return a == b
