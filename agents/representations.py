"""REINFORCE's two preference functions (:mod:`agents.reinforce`), on their own so that a
policy acts and is saved without its learner (:mod:`agents.policy`).

- :class:`GridTable`, discrete actions: the observation's cell on a regular grid of
  ``bins`` cells per dimension over the observation bounds (a state on or beyond a bound
  falls in the edge cell), and the table row θ[c(s), ·] of that cell.
- :class:`LinearMean`, continuous actions: μ(s) = W·φ(s) with φ(s) = (s, 1), W of shape
  (k, d + 1), the mean of the Gaussian policy.

Each saves as fields of a JSON object (``state()``) and is read back with every field
checked (:func:`read_grid_table`, :func:`read_linear_mean`) through
:class:`agents.learner_file.Fields`: a problem is one line naming the file and the field.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.learner_file import Fields


class Grid:
    """A regular grid of ``bins`` cells per dimension over ``[low, high]``."""

    def __init__(self, low: np.ndarray, high: np.ndarray, bins: int):
        self.low = np.asarray(low, dtype=np.float64).reshape(-1)
        self.high = np.asarray(high, dtype=np.float64).reshape(-1)
        if not (np.isfinite(self.low).all() and np.isfinite(self.high).all()):
            raise ValueError(
                f"invalid bounds [{self.low}, {self.high}]: a grid needs finite bounds"
            )
        if self.low.shape != self.high.shape or not (self.high > self.low).all():
            raise ValueError(f"invalid bounds [{self.low}, {self.high}]: expected high > low")
        self.bins = int(bins)
        self.n_cells = self.bins ** len(self.low)  # a Python int: no overflow
        self._strides = self.bins ** np.arange(len(self.low), dtype=np.int64)

    def cells(self, states: np.ndarray) -> np.ndarray:
        """The cell index of every state of a batch ``(n, d)``."""
        scaled = (np.asarray(states, dtype=np.float64) - self.low) / (self.high - self.low)
        index = np.clip(np.floor(scaled * self.bins).astype(np.int64), 0, self.bins - 1)
        return index @ self._strides


class GridTable:
    """θ[c(s), ·]: a row of preferences per cell of ``grid``, ``table`` of shape
    ``(n_cells, n_actions)`` (the learner's own array, updated in place)."""

    def __init__(self, grid: Grid, table: np.ndarray):
        self.grid, self.table = grid, table

    @property
    def n_actions(self) -> int:
        return self.table.shape[1]

    def values(self, states: np.ndarray) -> np.ndarray:
        """θ[c(s), ·] for a batch, ``(n, n_actions)``."""
        return self.table[self.grid.cells(states)]

    def state(self) -> dict[str, Any]:
        return {
            "low": self.grid.low.tolist(),
            "high": self.grid.high.tolist(),
            "preferences": self.table.tolist(),
        }


def linear_features(states: np.ndarray) -> np.ndarray:
    """φ(s) = (s, 1) for a batch ``(n, d)``."""
    states = np.asarray(states, dtype=np.float64).reshape(len(states), -1)
    return np.column_stack((states, np.ones(len(states))))


class LinearMean:
    """μ(s) = W·φ(s), ``weights`` W of shape ``(k, d + 1)`` (the learner's own array,
    updated in place)."""

    def __init__(self, weights: np.ndarray):
        self.weights = weights

    @property
    def n_outputs(self) -> int:
        return self.weights.shape[0]

    def values(self, states: np.ndarray) -> np.ndarray:
        """μ(s) for a batch, ``(n, k)``."""
        return linear_features(states) @ self.weights.T

    def state(self) -> dict[str, Any]:
        return {"weights": self.weights.tolist()}


def read_grid_table(
    state: Fields, observation_shape: list[int], bins: int, bins_field: str
) -> GridTable:
    """The grid's bounds ``low`` and ``high`` (one per value of a one-dimensional
    observation, high > low) and its table ``preferences``, a row per cell of ``bins``
    cells per dimension (read from the field ``bins_field``)."""
    if len(observation_shape) != 1:
        raise state.error(
            f"observation_shape {observation_shape}: expected one dimension, the vector a grid "
            "is over"
        )
    width = observation_shape[0]
    bounds = f"per value of observation_shape {observation_shape}"
    low = state.array("low", (width,), f"the grid's lower bound {bounds}")
    high = state.array("high", (width,), f"the grid's upper bound {bounds}")
    if not (high > low).all():
        raise state.fail(
            "high", f"{high.tolist()}: expected above {state.name}.low {low.tolist()}"
        )
    grid = Grid(low, high, bins)
    table = state.array(
        "preferences", (grid.n_cells, "n_actions"),
        f"a row of preferences per cell of the grid ({bins_field} {bins} per value of "
        f"observation_shape {observation_shape})",
    )
    return GridTable(grid, table)


def read_linear_mean(
    state: Fields, observation_shape: list[int], n_outputs: int, box: str
) -> LinearMean:
    """W from ``weights``: a row per action dimension (``n_outputs``, those of the action
    box in the field ``box``), of a weight per value of the observation and a constant."""
    return LinearMean(state.array(
        "weights", (n_outputs, int(np.prod(observation_shape)) + 1),
        f"a row per action dimension of {box}, of a weight per value of observation_shape "
        f"{observation_shape} and a constant",
    ))
