"""REINFORCE (Williams 1992) with a tabular softmax policy, the paper's linear baseline.

Section 4.2: "we further employ REINFORCE with same parameters: η = 0.1, ε = 0, while
the tabular representation [31] is used for REINFORCE."

## Representation
The continuous state is discretised on a regular grid over the observation bounds
(the env's Box, as its docstring states), ``bins`` cells per dimension (a state on or
beyond a bound falls in the edge cell); the policy is a softmax over preferences
θ[cell, a], all 0 at the start, with ε-greedy exploration:

    π(a|s) = exp θ[c(s), a] / Σ_b exp θ[c(s), b],      β = (1 - ε)·π + ε/|A|.

``bins = 10`` by default: Corridor's [-1, 11] gets cells of width 1.2 (six mean steps)
with a boundary at x = 5, where the optimal action changes; Mountain Car gets 100
cells and Acrobot 10^4, about as many cells as a 50-trajectory iteration can visit
repeatedly (a finer grid leaves most cells with a handful of visits per iteration).

## Update (one per iteration, on the m trajectories just sampled)
With R(τ) the paper's trajectory reward (:attr:`pb_core.trajectory.Trajectory.trajectory_reward`)
and the mean baseline b = (1/m) Σ_i R(τ_i):

    θ[c, a] += (η/m) Σ_i (R(τ_i) - b) Σ_t 1[c(s_t) = c] · w_t · (1[a = a_t] - π(a|s_t))

where w_t = (1 - ε)·π(a_t|s_t)/β(a_t|s_t) makes the sum the gradient of log β when
ε > 0 (w_t = 1 at the paper's ε = 0, the issue's update). The factor 1/m makes it the
REINFORCE estimate of the gradient of the expected R(τ) (paper, section 3.1).
"""

from __future__ import annotations

import time
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from agents.base import BatchLearner
from agents.policies import GibbsFamily, softmax
from pb_core.checks import check_number, check_positive_int
from pb_core.trajectory import Trajectory

MAX_TABLE_ENTRIES = 10_000_000
"""The largest table (cells × actions) REINFORCE builds: 80 MB of float64 preferences."""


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


def reinforce_update(
    preferences: np.ndarray,
    cells: list[np.ndarray],
    actions: list[np.ndarray],
    trajectory_rewards: np.ndarray,
    step_size: float,
    epsilon: float,
) -> None:
    """The update of the module docstring, in place on ``preferences`` (cells, actions)."""
    m = len(trajectory_rewards)
    advantages = trajectory_rewards - trajectory_rewards.mean()
    gradient = np.zeros_like(preferences)
    n_actions = preferences.shape[1]
    for advantage, c, a in zip(advantages, cells, actions, strict=True):
        policy = softmax(preferences[c])
        steps = np.arange(len(a))
        chosen = policy[steps, a]
        weight = (1.0 - epsilon) * chosen / ((1.0 - epsilon) * chosen + epsilon / n_actions)
        score = -policy * weight[:, None]
        score[steps, a] += weight
        np.add.at(gradient, c, advantage * score)
    preferences += (step_size / m) * gradient


class TabularReinforce(BatchLearner):
    """REINFORCE on a tabular softmax policy (see the module docstring).

    Hyperparameters, with the paper's defaults (section 4.2):

    - ``step_size`` η > 0 (0.1);
    - ``epsilon`` ε in [0, 1] (0);
    - ``n_trajectories`` m >= 1 (50);
    - ``bins`` >= 1, grid cells per state dimension (10, justified in the module docstring).
    """

    name: ClassVar[str] = "reinforce"

    def __init__(
        self,
        step_size: float = 0.1,
        epsilon: float = 0.0,
        n_trajectories: int = 50,
        bins: int = 10,
    ):
        self.step_size = check_number("step_size", step_size, 0.0, open_low=True)
        self.epsilon = check_number("epsilon", epsilon, 0.0, 1.0)
        self.n_trajectories = check_positive_int("n_trajectories", n_trajectories)
        self.bins = check_positive_int("bins", bins)
        self.family = GibbsFamily(self.epsilon)
        self.grid: Grid | None = None
        self.preferences: np.ndarray | None = None

    # ----- the policy --------------------------------------------------------------

    def _preferences(self, states: np.ndarray) -> np.ndarray:
        """θ[c(s), ·], the table rows of the states' cells."""
        return self.preferences[self._trained(self.grid).cells(states)]

    # ----- learning ----------------------------------------------------------------

    def _start(self, env: Any, rngs: list[np.random.Generator]) -> None:
        if not isinstance(env.single_action_space, spaces.Discrete):
            raise ValueError(
                f"invalid env action space {env.single_action_space}: tabular REINFORCE "
                "needs a Discrete action space"
            )
        space = env.single_observation_space
        if not isinstance(space, spaces.Box):
            raise ValueError(f"invalid env observation space {space}: a grid needs a Box")
        n_actions = int(env.single_action_space.n)
        entries = self.bins ** int(np.prod(space.shape)) * n_actions
        if entries > MAX_TABLE_ENTRIES:
            raise ValueError(
                f"invalid env for tabular REINFORCE: {self.bins} bins over "
                f"{int(np.prod(space.shape))} observation dimensions and {n_actions} actions "
                f"make {entries:.3g} table entries, expected at most {MAX_TABLE_ENTRIES:,}"
            )
        self.grid = Grid(space.low, space.high, self.bins)
        self.preferences = np.zeros((self.grid.n_cells, n_actions))

    def _update(self, sampled: list[Trajectory]) -> tuple[float, float]:
        clock = time.perf_counter()
        reinforce_update(
            self.preferences,
            [self.grid.cells(t.states) for t in sampled],
            [t.actions for t in sampled],
            np.array([t.trajectory_reward for t in sampled]),
            self.step_size,
            self.epsilon,
        )
        return 0.0, time.perf_counter() - clock

    # ----- persistence -------------------------------------------------------------

    def _state(self) -> dict[str, Any]:
        return {
            "low": self._trained(self.grid).low.tolist(),
            "high": self.grid.high.tolist(),
            "preferences": self.preferences.tolist(),
        }

    def _restore(self, state: dict[str, Any]) -> None:
        self.grid = Grid(state["low"], state["high"], self.bins)
        preferences = np.asarray(state["preferences"], dtype=np.float64)
        if preferences.ndim != 2 or len(preferences) != self.grid.n_cells:
            raise ValueError(
                f"invalid REINFORCE state: preferences of shape {preferences.shape}, "
                f"expected ({self.grid.n_cells}, n_actions)"
            )
        self.preferences = preferences
