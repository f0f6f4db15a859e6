"""Sarsa(λ) with a Fourier basis and adaptive step sizes, the paper's value-based baseline.

Section 4.2: "Sarsa(λ) uses the Fourier features [19], and its parameters are set to
be: γ = 1.0, λ = 0.9, ε = 0.01 with Fourier bases of order 3. The learning rate is
adaptive as in [9]." [19] is Konidaris, Osentoski & Thomas (2011), [9] Dabney & Barto
(2012).

Q(s, a) = w_a · φ(s) over the order-3 Fourier basis (:mod:`agents.fourier`,
:mod:`agents.linear_q`), acting ε-greedily. Per step, with accumulating traces
(Sutton & Barto, section 12.7, linear Sarsa(λ)):

    e ← γλ e + φ(s, a)
    δ = r + γ Q(s', a') - Q(s, a)            (δ = r - Q(s, a) when s' is terminal)
    x = (D e)ᵀ (γ φ(s', a') - φ(s, a))       (x = -(D e)ᵀ φ(s, a) when s' is terminal)
    if x < 0:  α ← min(α, 1/|x|)             (Dabney & Barto's "alpha bounds")
    w ← w + α δ D e

where φ(s, a) is φ(s) in the block of action a and zeros elsewhere, and D is the
diagonal of the per-basis rates 1/‖c_i‖ (1 for c = 0), so that feature i learns at
α_i = α/‖c_i‖ (Konidaris et al., section 4). α starts at the hyperparameter
``step_size`` (1, Dabney & Barto); the bounded α the run has reached is ``alpha``.

The bound uses the scaled traces D e. That is what keeps Dabney & Barto's guarantee
with per-basis rates: the update changes the TD error on the same transition to
δ(1 + αx), so α ≤ 1/|x| for x < 0 means it shrinks towards zero without changing sign.
(With the unscaled e the bound would be looser than needed by the factors 1/‖c_i‖ and
would not be the exact condition.)

An episode ends when the env says so. At a time-limit truncation s' is not terminal: the
last update bootstraps from Q(s', a') with a' drawn as usual, then the episode stops.

Iterations (``protocol.md``): one iteration is m episodes, run one after another on a
single env (row 0 of a one-row native vector env), with the weights updated after every
step, so that Sarsa(λ) sits on the same x-axis as the policy-gradient learners. Each
episode starts with fresh traces; α carries over between episodes (it only shrinks).
An iteration's whole time is reported as ``time_sampling``: acting and updating
interleave.

Continuous actions (the helicopter). Sarsa(λ) picks among a finite ``action_set``: Q
has one weight vector per listed action, and the env receives the listed action's
vector (recorded in the trajectory and returned by ``act``). The paper's helicopter run
cut the order from 3 to 2, whose 531,441 features per action are too many to update at
every step; ``agents/configs/sarsa.toml`` holds the feasible configuration that runs
here (order 1, nine actions around the hover trim).
"""

from __future__ import annotations

import time
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from agents.base import Learner
from agents.episodes import env_horizon
from agents.fourier import basis_size
from agents.learner_file import Fields
from agents.linear_q import LinearQ, LinearQPolicy
from agents.policies import EpsilonGreedyFamily
from agents.spaces import check_box_observations, is_discrete_from_zero
from pb_core.checks import check_number, check_positive_int
from pb_core.scoring import scoring_of
from pb_core.trajectory import Trajectory


def sarsa_lambda_update(
    weights: np.ndarray,
    traces: np.ndarray,
    rate_scales: np.ndarray,
    features: np.ndarray,
    action: int,
    reward: float,
    next_features: np.ndarray | None,
    next_action: int,
    discount: float,
    alpha: float,
) -> tuple[float, float]:
    """One TD update (module docstring), after ``traces`` already hold φ(s, a).

    ``next_features`` is None when s' is terminal. Updates ``weights`` in place and
    returns ``(α, δ)``: the bounded step size and the TD error before the update.
    """
    scaled_traces = traces * rate_scales
    if next_features is None:
        delta = reward - weights[action] @ features
        x = -(scaled_traces[action] @ features)
    else:
        delta = (
            reward + discount * (weights[next_action] @ next_features) - weights[action] @ features
        )
        x = discount * (scaled_traces[next_action] @ next_features) - (
            scaled_traces[action] @ features
        )
    if x < 0.0:
        alpha = min(alpha, 1.0 / -x)
    weights += (alpha * delta) * scaled_traces
    return float(alpha), float(delta)


class SarsaLambda(LinearQPolicy, Learner):
    """Sarsa(λ), order-n Fourier basis, alpha bounds (see the module docstring).

    Hyperparameters, with the paper's defaults (section 4.2):

    - ``order``: the Fourier basis order (3);
    - ``discount`` γ in [0, 1] (1.0);
    - ``trace_decay`` λ in [0, 1] (0.9), accumulating traces;
    - ``epsilon`` ε in [0, 1] (0.01), ε-greedy;
    - ``step_size``: α before any bound (1.0, Dabney & Barto); the bounded α is ``alpha``;
    - ``n_trajectories`` m (50): episodes per iteration;
    - ``action_set``: for a ``Box`` action space, the actions Sarsa(λ) chooses among, a
      list of action vectors inside the box (None on a ``Discrete`` space; module
      docstring).
    """

    name: ClassVar[str] = "sarsa"

    def __init__(
        self,
        order: int = 3,
        discount: float = 1.0,
        trace_decay: float = 0.9,
        epsilon: float = 0.01,
        step_size: float = 1.0,
        n_trajectories: int = 50,
        action_set: list[list[float]] | None = None,
    ):
        self.order = check_positive_int("order", order, minimum=0)
        self.discount = check_number("discount", discount, 0.0, 1.0)
        self.trace_decay = check_number("trace_decay", trace_decay, 0.0, 1.0)
        self.epsilon = check_number("epsilon", epsilon, 0.0, 1.0)
        self.step_size = check_number("step_size", step_size, 0.0, open_low=True)
        self.n_trajectories = check_positive_int("n_trajectories", n_trajectories)
        # The hyperparameter as plain lists (get_params, saving); the vectors as an array.
        self._action_vectors = _checked_action_set(action_set)
        self.action_set = None if self._action_vectors is None else self._action_vectors.tolist()
        self.family = EpsilonGreedyFamily(self.epsilon)
        self.q: LinearQ | None = None
        self.alpha = self.step_size

    # ----- learning ----------------------------------------------------------------

    @property
    def num_envs(self) -> int:
        """One row: Sarsa(λ) runs its episodes one after another."""
        return 1

    def _check_env(self, env: Any) -> None:
        """A one-row env, a Fourier basis's one-dimensional bounded Box of observations
        (of at most :data:`agents.fourier.MAX_FEATURES` features) and the actions Q is
        over (:meth:`_choice_space`)."""
        super()._check_env(env)
        if env.num_envs != 1:
            raise ValueError(
                f"invalid env with {env.num_envs} rows: Sarsa(λ) runs its episodes one after "
                "another on a one-row vector env"
            )
        space = env.single_observation_space
        check_box_observations(space, self.name, "its Fourier basis")
        self._choice_space(env.single_action_space)
        basis_size(self.order, len(space.low))

    def _start(self, env: Any, rngs: list[np.random.Generator]) -> None:
        self.q = LinearQ.for_spaces(
            env.single_observation_space, self._choice_space(env.single_action_space), self.order
        )
        self.alpha = self.step_size

    def _choice_space(self, action_space: Any) -> Any:
        """The discrete space Q is over: the env's, or the indices of ``action_set``."""
        if self.action_set is None:
            if not is_discrete_from_zero(action_space):
                hint = (
                    " (pass action_set, a list of action vectors inside the box)"
                    if isinstance(action_space, spaces.Box) else ""
                )
                raise ValueError(
                    f"invalid env action space {action_space} for {self.name}: expected "
                    f"Discrete(n) from 0, or a Box with action_set{hint}"
                )
            return action_space
        vectors = self._action_vectors
        if not isinstance(action_space, spaces.Box) or action_space.shape != vectors.shape[1:]:
            raise ValueError(
                f"invalid env action space {action_space}: action_set holds actions of "
                f"shape ({vectors.shape[1]},), expected a Box of that shape"
            )
        inside = np.all((vectors >= action_space.low) & (vectors <= action_space.high), axis=1)
        if not inside.all():
            bad = int(np.flatnonzero(~inside)[0])
            raise ValueError(
                f"invalid action_set[{bad}] {vectors[bad].tolist()}: expected an action inside "
                f"the box [{action_space.low.tolist()}, {action_space.high.tolist()}]"
            )
        return spaces.Discrete(len(vectors))

    def _action_set(self) -> np.ndarray | None:
        """With ``action_set``, the listed action vectors: what the policy plays for its
        choices (and what ``act`` and ``greedy`` return)."""
        return self._action_vectors

    def _iteration(
        self, env: Any, rng: np.random.Generator, reset_seed: int | None
    ) -> tuple[list[Trajectory], tuple[float, float, float]]:
        """m episodes of online Sarsa(λ), one after another (module docstring)."""
        clock = time.perf_counter()
        episodes = []
        for _ in range(self.n_trajectories):
            episodes.append(self._episode(env, rng, reset_seed))
            reset_seed = None
        return episodes, (time.perf_counter() - clock, 0.0, 0.0)

    def _choose(self, values: np.ndarray, rng: np.random.Generator) -> tuple[int, float]:
        """An ε-greedy action for one state's values, and its probability."""
        actions, probabilities = self.family.sample(values[None, :], rng)
        return int(actions[0]), float(probabilities[0])

    def _episode(self, env: Any, rng: np.random.Generator, reset_seed: int | None) -> Trajectory:
        """One episode of online Sarsa(λ) (module docstring)."""
        q = self.q
        weights, basis = q.weights, q.basis
        rate_scales = basis.learning_rate_scales()
        traces = np.zeros_like(weights)
        decay = self.discount * self.trace_decay
        observations, _ = env.reset(seed=reset_seed)
        state = observations[0]
        features = basis.features(state)
        action, probability = self._choose(weights @ features, rng)
        states, actions, probabilities, rewards = [], [], [], []
        action_set = self._action_vectors
        step_action = np.zeros(1, dtype=np.int64)
        while True:
            step_action[0] = action
            observations, reward, terminated, truncated, info = env.step(
                step_action if action_set is None else action_set[step_action]
            )
            states.append(state)
            actions.append(action)
            probabilities.append(probability)
            rewards.append(float(reward[0]))
            traces *= decay
            traces[action] += features
            if terminated[0]:
                self.alpha, _ = sarsa_lambda_update(
                    weights, traces, rate_scales, features, action, rewards[-1], None, 0,
                    self.discount, self.alpha,
                )
                break
            state = observations[0]
            next_features = basis.features(state)
            next_action, probability = self._choose(weights @ next_features, rng)
            self.alpha, _ = sarsa_lambda_update(
                weights, traces, rate_scales, features, action, rewards[-1], next_features,
                next_action, self.discount, self.alpha,
            )
            if truncated[0]:
                break
            features, action = next_features, next_action
        scoring = scoring_of(env)
        chosen = np.array(actions, dtype=np.int64)
        return Trajectory(
            states=np.array(states),
            actions=chosen if action_set is None else action_set[chosen],
            behaviour_probs=np.array(probabilities),
            rewards=np.array(rewards),
            terminated=bool(terminated[0]),
            truncated=bool(truncated[0]),
            goal_reached=bool(scoring.goal_reached(terminated, info)[0]),
            horizon=env_horizon(env),
            scoring=scoring,
        )

    # ----- persistence -------------------------------------------------------------

    def _state(self) -> dict[str, Any]:
        return {"q": self._trained(self.q).state(), "alpha": self.alpha}

    def _restore(self, state: Fields) -> None:
        """Q (:meth:`agents.linear_q.LinearQ.from_fields`; with ``action_set``, a row of
        weights per listed action) and α, in (0, ``step_size``]: it only shrinks."""
        state.only(("q", "alpha"))
        q = LinearQ.from_fields(state.object("q"), self.order, self.observation_shape)
        if self._action_vectors is not None and len(self._action_vectors) != q.n_actions:
            raise state.error(
                f"params.action_set of {len(self._action_vectors)} actions: expected "
                f"{q.n_actions}, the rows of {state.name}.q.weights"
            )
        self.alpha = state.number(
            "alpha", 0.0, self.step_size, "the bounded step size (from params.step_size down)"
        )
        self.q = q


def _checked_action_set(action_set: Any) -> np.ndarray | None:
    """``action_set`` as a float64 ``(n, k)`` array of finite actions, n >= 1, or None."""
    if action_set is None:
        return None
    try:
        array = np.array(action_set, dtype=np.float64)
    except (TypeError, ValueError):
        array = None
    if array is None or array.ndim != 2 or len(array) == 0 or not np.isfinite(array).all():
        raise ValueError(
            f"invalid action_set {action_set!r}: expected a non-empty list of finite action "
            "vectors of one length"
        )
    return array
