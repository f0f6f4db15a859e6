"""The action checks of every env: one per kind of action space, one-line errors.

A single env checks one action with :func:`check_action`; a vector env checks a batch
with :func:`validated_actions`, which returns the batch cast to the space's dtype. Nothing
is silently truncated: a float for a ``Discrete`` space is an error, not a cast.

``Box`` spaces (of a floating dtype) take actions of the space's shape (a batch: one row
per env) and of a real numeric dtype (integers or floats; bool, complex, object and
string arrays are errors), cast to the space's dtype; every element must be finite (NaN
and ±inf are errors). An element outside the bounds is an error, unless the dynamics
clip out-of-bound actions into the bounds themselves (``clips_actions=True``: the
helicopter does, as its original simulator did), in which case it is accepted as given.

Messages stay one short line for any batch: a malformed batch is named by its shape and
dtype, never by its repr, and a well-formed one by its first bad row.
"""

from __future__ import annotations

import re
from typing import Any

import numba
import numpy as np
from gymnasium import spaces


def _one_line_repr(value: Any) -> str:
    """``repr(value)`` on one line (numpy wraps the repr of a long array)."""
    return re.sub(r"\s*\n\s*", " ", repr(value))


def invalid_action_error(
    action: Any, space: spaces.Space, expected: str | None = None
) -> ValueError:
    """The one-line error for an action outside its space (``expected`` says what is wanted,
    by default an element of ``space``)."""
    expected = expected or f"an element of {space}"
    return ValueError(f"invalid action {_one_line_repr(action)}: expected {expected}")


def check_action(action: Any, space: spaces.Space, clips_actions: bool = False) -> Any:
    """``action`` if it is an action of ``space``, else the one-line error.

    A ``Box`` action is returned as an array of the space's dtype (module docstring;
    ``clips_actions``: out-of-bound elements are accepted); any other action as given.
    """
    if isinstance(space, spaces.Box):
        return _checked_box_action(action, space, clips_actions)
    if not space.contains(action):
        raise invalid_action_error(action, space)
    return action


def validated_actions(
    actions: Any, space: spaces.Space, num_envs: int, clips_actions: bool = False
) -> np.ndarray:
    """A batch of ``num_envs`` actions of ``space`` as an array of the space's dtype.

    ``clips_actions`` (``Box`` only): the dynamics clip out-of-bound actions themselves,
    so finite elements outside the bounds are accepted.
    """
    if isinstance(space, spaces.Discrete):
        return validated_discrete_actions(actions, space, num_envs)
    if isinstance(space, spaces.Box):
        return validated_box_actions(actions, space, num_envs, clips_actions)
    raise TypeError(f"no batch action check for the space {space}")


def validated_discrete_actions(
    actions: Any, space: spaces.Discrete, num_envs: int
) -> np.ndarray:
    """An integer array of shape ``(num_envs,)`` with every element in ``space``, as int64."""
    array = np.asarray(actions)
    if array.shape != (num_envs,) or array.dtype.kind not in "iu":
        # The shape and dtype, not the array: a repr of many rows spans many lines.
        raise ValueError(
            f"invalid actions of shape {array.shape} and dtype {array.dtype}: expected "
            f"an integer array of shape ({num_envs},) with elements of {space}"
        )
    row = first_invalid_row(array, int(space.start), int(space.n))
    if row >= 0:
        raise ValueError(
            f"invalid action {int(array[row])} in row {row}: expected an element of {space}"
        )
    return array.astype(np.int64, copy=False)


def _box_expectation(space: spaces.Box, clips_actions: bool) -> str:
    """What a ``Box`` action must be, for the error messages."""
    if clips_actions:
        return f"a finite real array of shape {space.shape} (the dynamics clip it into {space})"
    return f"a finite element of {space}"


def _require_floating_box(space: spaces.Box) -> None:
    """A ``Box`` of actions needs a floating dtype: a cast to an integer one would truncate."""
    if space.dtype.kind != "f":
        raise TypeError(f"no action check for the space {space}: expected a floating Box")


def _cast_to(array: np.ndarray, space: spaces.Box) -> np.ndarray:
    """``array`` in the space's dtype (itself when it already is: no copy, no cast)."""
    if array.dtype == space.dtype:
        # np.errstate costs about as much as a batch step's whole transition.
        return array
    # A float too large for the space's dtype becomes inf, which the finiteness check rejects.
    with np.errstate(over="ignore"):
        return array.astype(space.dtype, copy=False)


def _checked_box_action(action: Any, space: spaces.Box, clips_actions: bool) -> np.ndarray:
    """One ``Box`` action as an array of the space's dtype (module docstring)."""
    _require_floating_box(space)
    expected = _box_expectation(space, clips_actions)
    try:
        array = np.asarray(action)
    except (TypeError, ValueError):
        # A ragged sequence, which numpy refuses to make an array of.
        raise ValueError(
            f"invalid action of type {type(action).__name__}: expected {expected}"
        ) from None
    if array.shape != space.shape or array.dtype.kind not in "iuf":
        # The shape and dtype, not the array: a batch passed by mistake spans many lines.
        raise ValueError(
            f"invalid action of shape {array.shape} and dtype {array.dtype}: expected {expected}"
        )
    cast = _cast_to(array, space)
    inside = clips_actions or bool(((cast >= space.low) & (cast <= space.high)).all())
    if not (inside and np.isfinite(cast).all()):
        raise invalid_action_error(action, space, expected)
    return cast


def validated_box_actions(
    actions: Any, space: spaces.Box, num_envs: int, clips_actions: bool
) -> np.ndarray:
    """A real array of shape ``(num_envs, *space.shape)``, each row a valid action, cast to
    the space's dtype (module docstring)."""
    _require_floating_box(space)
    array = np.asarray(actions)
    shape = (num_envs, *space.shape)
    if array.shape != shape or array.dtype.kind not in "iuf":
        raise ValueError(
            f"invalid actions of shape {array.shape} and dtype {array.dtype}: expected "
            f"a real array of shape {shape} with rows of {space}"
        )
    cast = _cast_to(array, space)
    row = first_invalid_box_row(
        cast.reshape(num_envs, -1), space.low.ravel(), space.high.ravel(), not clips_actions
    )
    if row >= 0:
        raise ValueError(
            f"invalid action {_one_line_repr(array[row])} in row {row}: expected "
            f"{_box_expectation(space, clips_actions)}"
        )
    return cast


@numba.njit(cache=True)
def first_invalid_row(actions: np.ndarray, start: int, num_actions: int) -> int:
    """The first row whose action is outside ``[start, start + num_actions)``, or -1."""
    for row in range(len(actions)):
        if actions[row] < start or actions[row] >= start + num_actions:
            return row
    return -1


@numba.njit(cache=True)
def first_invalid_box_row(
    actions: np.ndarray, low: np.ndarray, high: np.ndarray, check_bounds: bool
) -> int:
    """The first row of ``(n, k)`` actions with a non-finite element (or, with
    ``check_bounds``, one outside ``[low, high]``), or -1."""
    for row in range(actions.shape[0]):
        for column in range(actions.shape[1]):
            value = actions[row, column]
            if not np.isfinite(value):
                return row
            if check_bounds and (value < low[column] or value > high[column]):
                return row
    return -1
