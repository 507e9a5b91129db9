"""The JSON messages of one topic as numpy columns: one array per field, one row per message.

Numbers become float64 (``null`` → NaN), or int64 when every value is an integer (uint64 past
its range, as the CAN senders' ids); booleans bool; arrays of numbers an (N, …) float64 array
(a ``null`` row all NaN: FSMCC's F̂ is ``null`` under the other controllers); strings numpy
strings; a field ``null`` throughout an all-NaN (N,) array. What has no fixed shape (ragged
arrays, objects, mixed types) stays an object array of the decoded values.
"""

from collections.abc import Sequence
from typing import Any

import numpy as np

_SHAPE_ERRORS = (ValueError, TypeError, OverflowError)


def columns(messages: Sequence[Any]) -> dict[str, np.ndarray]:
    """Field name → column, fields in the order they first appear; a message that is not a
    JSON object counts as one field ``value``; a field a message lacks is ``null`` there."""
    objects = [m if type(m) is dict else {"value": m} for m in messages]
    names = dict.fromkeys(name for message in objects for name in message)
    return {name: column([message.get(name) for message in objects]) for name in names}


def column(values: Sequence[Any]) -> np.ndarray:
    """One field's values as the array the module docstring describes."""
    sample = next((value for value in values if value is not None), None)
    if sample is None:
        return np.full(len(values), np.nan)
    try:
        if isinstance(sample, bool):
            return _booleans(values)
        if isinstance(sample, int | float):
            return _numbers(values)
        if isinstance(sample, list):
            return _arrays(values, sample)
        if isinstance(sample, str) and all(type(value) is str for value in values):
            return np.array(values, dtype=np.str_)
    except _SHAPE_ERRORS:
        pass
    out = np.empty(len(values), dtype=object)
    out[:] = values
    return out


def _booleans(values: Sequence[Any]) -> np.ndarray:
    if not all(type(value) is bool for value in values):
        raise TypeError("not all booleans")  # None would silently become False
    return np.array(values, dtype=bool)


def _numbers(values: Sequence[Any]) -> np.ndarray:
    if all(type(value) is int for value in values):
        try:
            return np.array(values, dtype=np.int64)
        except OverflowError:
            return np.array(values, dtype=np.uint64)
    if any(type(value) not in (int, float) for value in values if value is not None):
        raise TypeError("not all numbers")
    return np.array([np.nan if value is None else value for value in values], dtype=np.float64)


def _arrays(values: Sequence[Any], sample: list) -> np.ndarray:
    filler = np.full(np.shape(sample), np.nan)
    rows = [filler if value is None else value for value in values]
    out = np.array(rows, dtype=np.float64)
    if out.ndim != 1 + filler.ndim:  # every row must have the sample's shape
        raise ValueError("rows of different shapes")
    return out
