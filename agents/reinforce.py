"""REINFORCE (Williams 1992), the paper's linear baseline: a tabular softmax policy over
discrete actions, a linear Gaussian policy over continuous ones.

Section 4.2: "we further employ REINFORCE with same parameters: η = 0.1, ε = 0, while
the tabular representation [31] is used for REINFORCE." Section 4.3 (the helicopter):
"tabular representation would also cause such problem, so we have to use original
features".

## Representation, discrete actions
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

## Continuous actions (a bounded one-dimensional ``Box``)
The policy is a Gaussian of width σ (``width``, the paper's δ = 0.05 of section 4.3)
around a linear function of the raw observation, with ε-greedy exploration uniform in
the action box (:class:`agents.policies.GaussianFamily`):

    μ(s) = W·φ(s),  φ(s) = (s, 1),      π(a|s) = Π_k N(a_k; μ_k(s), σ²),

W of shape (k, d + 1), all 0 at the start, samples clipped to the box. The same update
with the Gaussian's score:

    W += (η/m) Σ_i (R(τ_i) - b) Σ_t ∂ log β(a_t|s_t)/∂μ ⊗ φ(s_t),

∂ log β/∂μ_k = (a_tk - μ_k(s_t))/σ² at ε = 0. The raw features are the observation as
the env gives it (the helicopter's are within ±20).
"""

from __future__ import annotations

import time
from typing import Any, ClassVar

import numpy as np

from agents.base import BatchLearner
from agents.learner_file import Fields, read_box
from agents.policies import GaussianFamily, GibbsFamily, is_bounded_vector_box, softmax
from agents.spaces import check_box_observations, is_discrete_from_zero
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


def linear_features(states: np.ndarray) -> np.ndarray:
    """φ(s) = (s, 1) for a batch ``(n, d)``."""
    states = np.asarray(states, dtype=np.float64).reshape(len(states), -1)
    return np.column_stack((states, np.ones(len(states))))


def linear_gaussian_update(
    weights: np.ndarray,
    family: GaussianFamily,
    states: list[np.ndarray],
    actions: list[np.ndarray],
    trajectory_rewards: np.ndarray,
    step_size: float,
) -> None:
    """The continuous update of the module docstring, in place on ``weights`` (k, d + 1)."""
    m = len(trajectory_rewards)
    advantages = trajectory_rewards - trajectory_rewards.mean()
    gradient = np.zeros_like(weights)
    for advantage, s, a in zip(advantages, states, actions, strict=True):
        features = linear_features(s)
        score = family.log_gradient(features @ weights.T, a)
        gradient += advantage * (score.T @ features)
    weights += (step_size / m) * gradient


class Reinforce(BatchLearner):
    """REINFORCE on a tabular softmax policy (discrete actions) or a linear Gaussian one
    (continuous actions), chosen by the env's action space (see the module docstring).

    Hyperparameters, with the paper's defaults (sections 4.2 and 4.3):

    - ``step_size`` η > 0 (0.1);
    - ``epsilon`` ε in [0, 1] (0);
    - ``n_trajectories`` m >= 1 (50);
    - ``bins`` >= 1, grid cells per state dimension (10, justified in the module
      docstring; discrete actions);
    - ``width`` σ > 0, the Gaussian width (0.05; continuous actions).
    """

    name: ClassVar[str] = "reinforce"

    def __init__(
        self,
        step_size: float = 0.1,
        epsilon: float = 0.0,
        n_trajectories: int = 50,
        bins: int = 10,
        width: float = 0.05,
    ):
        self.step_size = check_number("step_size", step_size, 0.0, open_low=True)
        self.epsilon = check_number("epsilon", epsilon, 0.0, 1.0)
        self.n_trajectories = check_positive_int("n_trajectories", n_trajectories)
        self.bins = check_positive_int("bins", bins)
        self.width = check_number("width", width, 0.0, open_low=True)
        self.family = GibbsFamily(self.epsilon)
        self.grid: Grid | None = None
        self.preferences: np.ndarray | None = None
        self.weights: np.ndarray | None = None  # continuous actions: W of μ(s) = W·φ(s)

    # ----- the policy --------------------------------------------------------------

    def _preferences(self, states: np.ndarray) -> np.ndarray:
        """θ[c(s), ·], the table rows of the states' cells, or μ(s) = W·φ(s)."""
        if self.weights is not None:
            return linear_features(states) @ self.weights.T
        return self.preferences[self._trained(self.grid).cells(states)]

    # ----- learning ----------------------------------------------------------------

    def _check_env(self, env: Any) -> None:
        """Linear Gaussian REINFORCE takes a Box of observations (any shape, flattened)
        and a bounded one-dimensional Box of actions; tabular REINFORCE takes
        ``Discrete(n)`` actions from 0 and a grid's one-dimensional, bounded Box of
        observations of at most :data:`MAX_TABLE_ENTRIES` cells × actions."""
        super()._check_env(env)
        action_space = env.single_action_space
        if is_bounded_vector_box(action_space):
            return
        if not is_discrete_from_zero(action_space):
            raise ValueError(
                f"invalid env action space {action_space} for {self.name}: expected "
                "Discrete(n) from 0 (tabular REINFORCE) or a bounded one-dimensional Box "
                "(linear Gaussian REINFORCE)"
            )
        space = env.single_observation_space
        check_box_observations(space, self.name, "its grid")
        n_actions = int(action_space.n)
        entries = self.bins ** len(space.low) * n_actions
        if entries > MAX_TABLE_ENTRIES:
            raise ValueError(
                f"invalid env for tabular REINFORCE: {self.bins} bins over "
                f"{len(space.low)} observation dimensions and {n_actions} actions "
                f"make {entries:.3g} table entries, expected at most {MAX_TABLE_ENTRIES:,}"
            )

    def _start(self, env: Any, rngs: list[np.random.Generator]) -> None:
        action_space = env.single_action_space
        if is_bounded_vector_box(action_space):
            self._linear_policy(action_space.low, action_space.high)
            self.weights = np.zeros(
                (action_space.shape[0], int(np.prod(env.single_observation_space.shape)) + 1)
            )
            return
        space = env.single_observation_space
        self.grid = Grid(space.low, space.high, self.bins)
        self.preferences = np.zeros((self.grid.n_cells, int(action_space.n)))

    def _linear_policy(self, low: np.ndarray, high: np.ndarray) -> None:
        self.grid = None
        self.preferences = None
        self.family = GaussianFamily(self.width, low, high, self.epsilon)

    def _update(self, sampled: list[Trajectory]) -> tuple[float, float]:
        clock = time.perf_counter()
        if self.weights is not None:
            linear_gaussian_update(
                self.weights, self.family,
                [t.states for t in sampled], [t.actions for t in sampled],
                np.array([t.trajectory_reward for t in sampled]), self.step_size,
            )
            return 0.0, time.perf_counter() - clock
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
        if self.weights is not None:
            return {
                "action_low": self.family.low.tolist(),
                "action_high": self.family.high.tolist(),
                "weights": self.weights.tolist(),
            }
        return {
            "low": self._trained(self.grid).low.tolist(),
            "high": self.grid.high.tolist(),
            "preferences": self.preferences.tolist(),
        }

    def _restore(self, state: Fields) -> None:
        """The saved policy (:meth:`_state`), its every field checked: the action box and
        W over the observation's features (continuous actions), or the grid's bounds and
        its table of a row per cell (discrete)."""
        shape = list(self.observation_shape)
        width = int(np.prod(shape))
        if "weights" in state or "action_low" in state:
            state.only(("action_low", "action_high", "weights"))
            low, high = read_box(state)
            self.weights = state.array(
                "weights", (len(low), width + 1),
                f"a row per action dimension of {state.name}.action_low, of a weight per "
                f"value of observation_shape {shape} and a constant",
            )
            self._linear_policy(low, high)
            return
        state.only(("low", "high", "preferences"))
        if len(shape) != 1:
            raise state.error(
                f"observation_shape {shape}: expected one dimension, the vector a grid is over"
            )
        bounds = f"per value of observation_shape {shape}"
        low = state.array("low", (width,), f"the grid's lower bound {bounds}")
        high = state.array("high", (width,), f"the grid's upper bound {bounds}")
        if not (high > low).all():
            raise state.fail(
                "high", f"{high.tolist()}: expected above {state.name}.low {low.tolist()}"
            )
        self.grid = Grid(low, high, self.bins)
        self.preferences = state.array(
            "preferences", (self.grid.n_cells, "n_actions"),
            f"a row of preferences per cell of the grid (params.bins {self.bins} per value of "
            f"observation_shape {shape})",
        )
