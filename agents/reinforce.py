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
from agents.representations import (
    Grid,
    GridTable,
    LinearMean,
    linear_features,
    read_grid_table,
    read_linear_mean,
)
from agents.spaces import check_box_observations, is_discrete_from_zero
from pb_core.checks import check_number, check_positive_int
from pb_core.trajectory import Trajectory

MAX_TABLE_ENTRIES = 10_000_000
"""The largest table (cells × actions) REINFORCE builds: 80 MB of float64 preferences."""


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

    def _preference_model(self) -> GridTable | LinearMean:
        """θ[c(s), ·], the table rows of the states' cells, or μ(s) = W·φ(s)
        (:mod:`agents.representations`), over the learner's own arrays."""
        if self.weights is not None:
            return LinearMean(self.weights)
        return GridTable(self._trained(self.grid), self.preferences)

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
                **LinearMean(self.weights).state(),
            }
        return self._preference_model().state()

    def _restore(self, state: Fields) -> None:
        """The saved policy (:meth:`_state`), its every field checked: the action box and
        W over the observation's features (continuous actions), or the grid's bounds and
        its table of a row per cell (discrete; :mod:`agents.representations`)."""
        shape = list(self.observation_shape)
        if "weights" in state or "action_low" in state:
            state.only(("action_low", "action_high", "weights"))
            low, high = read_box(state)
            self.weights = read_linear_mean(
                state, shape, len(low), f"{state.name}.action_low"
            ).weights
            self._linear_policy(low, high)
            return
        state.only(("low", "high", "preferences"))
        table = read_grid_table(state, shape, self.bins, "params.bins")
        self.grid, self.preferences = table.grid, table.table
