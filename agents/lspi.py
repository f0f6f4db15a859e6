"""LSPI (Lagoudakis & Parr 2003) with an order-3 Fourier basis, the paper's batch baseline.

Section 4.2: "LSPI is a batch reinforcement learning algorithm and its parameters are
set to be: γ = 1.0, ε = 0.01 with Fourier bases of order 3."

Q(s, a) = w_a · φ(s) over the Fourier basis (:mod:`agents.fourier`,
:mod:`agents.linear_q`); φ(s, a) is φ(s) in the block of action a, zeros elsewhere.

## One iteration (``protocol.md``)
1. Sample m trajectories in lockstep (:func:`agents.base.sample_trajectories`) with
   the ε-greedy policy over the current Q (ties split evenly; the first iteration's
   Q = 0 makes it uniform). The policy is fixed during sampling, so lockstep rows are
   exactly m independent rollouts.
2. Add their transitions (s, a, r, s') to the sample set. s' of step t is the state of
   step t + 1; the last step of a goal-reaching trajectory has a terminal s'
   (φ(s', ·) = 0); the last step of a truncated one is dropped, since the sampler does
   not keep the state after the time limit (one transition in 2000). The set keeps the
   newest ``max_samples`` transitions (default 50,000: the last 25 unfinished
   trajectories of Mountain Car or Acrobot, more once episodes are short; with
   Acrobot's 256 features per action its cached features take 200 MB).
3. Policy iteration: from the current weights, repeat LSTDQ with π(s') the greedy
   action (first maximiser) of the last weights, until ‖w_new - w‖₂ ≤ ``tolerance``·
   max(1, ‖w‖₂) (relative, because with γ = 1 the values are of the order of the
   episode length) or ``max_policy_iterations`` solves.

## LSTDQ
    A = (1/n) Σ φ(s, a) (φ(s, a) - γ φ(s', π(s')))ᵀ + ρ I,   b = (1/n) Σ φ(s, a) r,
    w = A⁻¹ b                                                  (np.linalg.solve)

The means (1/n) leave the solution of the unregularised system unchanged and make
ρ = ``ridge`` independent of the sample count. A is built block by block with matrix
products: block (a, a) is Σ φφᵀ over the samples of action a, block (a, a') takes
-γ Σ φ(s) φ(s')ᵀ over the samples of action a whose s' is non-terminal and has
π(s') = a'.

What the ridge does with γ = 1: without discounting A is singular whenever no sample
ends at the goal in some direction of weight space (the constant features: φ(s, a) -
φ(s', π(s')) cancels there), since the value of never finishing is unbounded. The ridge
acts there like a discount of about 1 - ρ: those values stay finite, of order r̄/ρ.
Where the samples determine Q, ρ changes it by a relative O(ρ‖A⁻¹‖). The default
ρ = 1e-2 (an effective horizon of about 100 steps on the undetermined directions) was
chosen by measurement: with ρ = 1e-4 (1e-3) LSPI got stuck for good in a policy that
never exits on 1 (1) of 5 Corridor seeds and 1 (0) of 4 Mountain Car seeds at m = 5,
because values of order -1/ρ in the looping region swamp what a 4- or 16-feature basis
can represent; with 1e-2 every one of those seeds learned.
"""

from __future__ import annotations

import time
from typing import Any, ClassVar

import numpy as np

from agents.base import BatchLearner
from agents.fourier import basis_size
from agents.learner_file import Fields, shown
from agents.linear_q import LinearQ, LinearQPolicy
from agents.policies import EpsilonGreedyFamily
from agents.spaces import check_box_observations, is_discrete_from_zero
from pb_core.checks import check_number, check_positive_int
from pb_core.trajectory import Trajectory

MAX_SYSTEM_SIZE = 10_000
"""The largest LSTDQ system LSPI solves, features × actions: its matrix A takes
8·size² bytes (800 MB at the limit; Acrobot's 256 features × 3 actions take 4.7 MB)."""


def lstdq_fixed_terms(
    features: np.ndarray, actions: np.ndarray, rewards: np.ndarray, n_actions: int
) -> tuple[np.ndarray, np.ndarray]:
    """The policy-independent sums of LSTDQ: Σ φ(s, a) φ(s, a)ᵀ and Σ φ(s, a) r.

    Computed once per sample set and reused by every solve of policy iteration.
    """
    k = features.shape[1]
    a_matrix = np.zeros((n_actions * k, n_actions * k))
    b_vector = np.zeros(n_actions * k)
    for a in range(n_actions):
        rows = actions == a
        block = slice(a * k, (a + 1) * k)
        phi = features[rows]
        a_matrix[block, block] = phi.T @ phi
        b_vector[block] = phi.T @ rewards[rows]
    return a_matrix, b_vector


def lstdq(
    features: np.ndarray,
    actions: np.ndarray,
    rewards: np.ndarray,
    next_features: np.ndarray,
    next_actions: np.ndarray,
    terminal: np.ndarray,
    n_actions: int,
    discount: float,
    ridge: float,
    fixed_terms: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """LSTDQ's weights (module docstring), shape ``(n_actions, n_features)``.

    ``features[i]`` is φ(s_i), ``next_features[i]`` φ(s'_i) (ignored where
    ``terminal[i]``), ``next_actions[i]`` π(s'_i); ``fixed_terms`` is
    :func:`lstdq_fixed_terms` of the same samples, if already computed.
    """
    n, k = features.shape
    if fixed_terms is None:
        fixed_terms = lstdq_fixed_terms(features, actions, rewards, n_actions)
    a_matrix, b_vector = fixed_terms[0].copy(), fixed_terms[1] / n
    live = ~terminal
    for a in range(n_actions):
        rows = (actions == a) & live
        for next_a in range(n_actions):
            pairs = rows & (next_actions == next_a)
            if pairs.any():
                a_matrix[a * k : (a + 1) * k, next_a * k : (next_a + 1) * k] -= discount * (
                    features[pairs].T @ next_features[pairs]
                )
    a_matrix /= n
    a_matrix[np.diag_indices_from(a_matrix)] += ridge
    return np.linalg.solve(a_matrix, b_vector).reshape(n_actions, k)


class _SampleSet:
    """The newest ``capacity`` transitions, with their cached features."""

    def __init__(self, capacity: int):
        self.capacity = capacity
        self.columns: dict[str, np.ndarray] | None = None

    def add(self, columns: dict[str, np.ndarray]) -> None:
        if self.columns is not None:
            columns = {
                key: np.concatenate((self.columns[key], value)) for key, value in columns.items()
            }
        self.columns = {key: value[-self.capacity :] for key, value in columns.items()}

    def __len__(self) -> int:
        return 0 if self.columns is None else len(self.columns["actions"])


def transitions(trajectories: list[Trajectory]) -> dict[str, np.ndarray]:
    """(s, a, r, s', terminal) of every trajectory (module docstring, step 2)."""
    parts: dict[str, list[np.ndarray]] = {
        "states": [], "actions": [], "rewards": [], "next_states": [], "terminal": []
    }
    for t in trajectories:
        keep = t.length if t.terminated else t.length - 1
        if keep <= 0:
            continue
        next_states = np.concatenate((t.states[1:], t.states[-1:]))  # last one: terminal
        terminal = np.zeros(t.length, dtype=np.bool_)
        terminal[-1] = t.terminated
        parts["states"].append(t.states[:keep])
        parts["actions"].append(t.actions[:keep])
        parts["rewards"].append(t.rewards[:keep])
        parts["next_states"].append(next_states[:keep])
        parts["terminal"].append(terminal[:keep])
    return {key: np.concatenate(value) for key, value in parts.items() if value}


class LSPI(LinearQPolicy, BatchLearner):
    """LSPI with LSTDQ on an order-n Fourier basis (see the module docstring).

    Hyperparameters, with the paper's defaults (section 4.2) where it gives them:

    - ``order``: the Fourier basis order (3);
    - ``discount`` γ in [0, 1] (1.0);
    - ``epsilon`` ε in [0, 1] (0.01), ε-greedy sampling;
    - ``n_trajectories`` m (50): trajectories added per iteration;
    - ``max_samples`` (50,000): the sample-set cap, newest kept;
    - ``ridge`` ρ >= 0 (1e-2): added to the diagonal of the mean-normalised A;
    - ``tolerance`` (1e-3): relative weight change that ends policy iteration;
    - ``max_policy_iterations`` (10): LSTDQ solves per iteration at most.
    """

    name: ClassVar[str] = "lspi"

    def __init__(
        self,
        order: int = 3,
        discount: float = 1.0,
        epsilon: float = 0.01,
        n_trajectories: int = 50,
        max_samples: int = 50_000,
        ridge: float = 1e-2,
        tolerance: float = 1e-3,
        max_policy_iterations: int = 10,
    ):
        self.order = check_positive_int("order", order, minimum=0)
        self.discount = check_number("discount", discount, 0.0, 1.0)
        self.epsilon = check_number("epsilon", epsilon, 0.0, 1.0)
        self.family = EpsilonGreedyFamily(self.epsilon)
        self.n_trajectories = check_positive_int("n_trajectories", n_trajectories)
        self.max_samples = check_positive_int("max_samples", max_samples)
        self.ridge = check_number("ridge", ridge, 0.0)
        self.tolerance = check_number("tolerance", tolerance, 0.0, open_low=True)
        self.max_policy_iterations = check_positive_int(
            "max_policy_iterations", max_policy_iterations
        )
        self.q: LinearQ | None = None
        self.policy_iterations: list[int] = []
        self._samples: _SampleSet | None = None

    # ----- learning ----------------------------------------------------------------

    def _check_env(self, env: Any) -> None:
        """A Fourier basis's one-dimensional bounded Box of observations, ``Discrete(n)``
        actions from 0, and an LSTDQ system of at most :data:`MAX_SYSTEM_SIZE`."""
        super()._check_env(env)
        space, action_space = env.single_observation_space, env.single_action_space
        check_box_observations(space, self.name, "its Fourier basis")
        if not is_discrete_from_zero(action_space):
            raise ValueError(
                f"invalid env action space {action_space} for {self.name}: expected "
                "Discrete(n) from 0"
            )
        n_features, n_actions = basis_size(self.order, len(space.low)), int(action_space.n)
        size = n_features * n_actions
        if size > MAX_SYSTEM_SIZE:
            raise ValueError(
                f"invalid env for LSPI: {n_features} features × {n_actions} actions make an "
                f"LSTDQ system of size {size:,} ({8 * size**2 / 2**30:.1f} GiB), expected at "
                f"most {MAX_SYSTEM_SIZE:,}"
            )

    def _start(self, env: Any, rngs: list[np.random.Generator]) -> None:
        self.q = LinearQ.for_spaces(
            env.single_observation_space, env.single_action_space, self.order
        )
        self.policy_iterations = []
        self._samples = _SampleSet(self.max_samples)

    def _update(self, sampled: list[Trajectory]) -> tuple[float, float]:
        """Add the iteration's transitions to the sample set, then run policy iteration."""
        clock = time.perf_counter()
        fresh = transitions(sampled)
        if fresh:
            basis = self.q.basis
            self._samples.add({
                "features": basis.features(fresh["states"]),
                "actions": fresh["actions"],
                "rewards": fresh["rewards"],
                "next_features": basis.features(fresh["next_states"]),
                "terminal": fresh["terminal"],
            })
        if len(self._samples):
            self.policy_iterations.append(self._policy_iteration(self._samples.columns))
        return 0.0, time.perf_counter() - clock

    def _policy_iteration(self, columns: dict[str, np.ndarray]) -> int:
        """Step 3 of the module docstring; returns the number of LSTDQ solves."""
        weights = self.q.weights
        fixed = lstdq_fixed_terms(
            columns["features"], columns["actions"], columns["rewards"], self.q.n_actions
        )
        solves = 0
        while solves < self.max_policy_iterations:
            next_actions = (columns["next_features"] @ weights.T).argmax(axis=1)
            new_weights = lstdq(
                columns["features"], columns["actions"], columns["rewards"],
                columns["next_features"], next_actions, columns["terminal"],
                self.q.n_actions, self.discount, self.ridge, fixed_terms=fixed,
            )
            solves += 1
            change = np.linalg.norm(new_weights - weights)
            threshold = self.tolerance * max(1.0, float(np.linalg.norm(weights)))
            weights = new_weights
            if change <= threshold:
                break
        self.q.weights = weights
        return solves

    # ----- persistence -------------------------------------------------------------

    def _state(self) -> dict[str, Any]:
        return {"q": self._trained(self.q).state(), "policy_iterations": self.policy_iterations}

    def _restore(self, state: Fields) -> None:
        """Q (:meth:`agents.linear_q.LinearQ.from_fields`) and the LSTDQ solves of every
        iteration, each in 1..``max_policy_iterations``."""
        state.only(("q", "policy_iterations"))
        q = LinearQ.from_fields(state.object("q"), self.order, self.observation_shape)
        what = f"the LSTDQ solves of each iteration, in 1..{self.max_policy_iterations}"
        solves = (
            np.zeros(0, dtype=np.int64) if state.get("policy_iterations") == []
            else state.array("policy_iterations", ("n",), what, integer=True)
        )
        if ((solves < 1) | (solves > self.max_policy_iterations)).any():
            raise state.fail("policy_iterations", f"{shown(solves.tolist())}: expected {what}")
        self.q = q
        self.policy_iterations = solves.tolist()
