"""PolicyBoost (Algorithm 1 of "Boosting Nonparametric Policies"), discrete actions.

The policy is a Gibbs (softmax) distribution over a potential Ψ(s, ·) that is an
additive model of LightGBM regression trees (:mod:`agents.potential`), with ε-greedy
exploration:

    π(a|s) = exp Ψ(s, a) / Σ_b exp Ψ(s, b),      β(a|s) = (1 - ε)·π(a|s) + ε/|A|

where β is the behaviour policy that samples the trajectories (line 4).

## The gradient labels (line 5), derived

The centralised objective is Eq. 5, ρ'(π) = ∫ p(τ|π)(R(τ) - R̄) dτ, and its estimate on
the training set S = S_t ∪ Pool_best ∪ Pool_uniform of M trajectories is Eq. 6:

    ∇ρ'_S(π) = (1/M) Σ_i ∇ log p^π(τ_i) · (R(τ_i) - R̄_S).

Point-wise (section 3.1), the functional gradient is taken with respect to the value
Ψ(s_t, a_t) at every observed pair of τ_i. The only factor of p^π(τ_i) that depends on
Ψ(s_t, ·) is the probability with which a_t was drawn at s_t, β(a_t|s_t), so

    ∂ log p^π(τ_i) / ∂Ψ(s_t, a_t) = ∂ log β(a_t|s_t) / ∂Ψ(s_t, a_t)
                                  = (1 - ε) · ∂π(a_t|s_t)/∂Ψ(s_t, a_t) / β(a_t|s_t)
                                  = (1 - ε) · π(1 - π) / β               (Eq. 3 for ∂π/∂Ψ)

with π = π(a_t|s_t). With ε = 0 this is 1 - π(a_t|s_t): the paper's
p(s'|s, a)/p^π(s'|s) factor (section 3.1) equals 1/π(a|s) when the next state
identifies the action taken, which is this case. The label of (s_t, a_t) in τ_i is

    y_it = (1/M) · (R(τ_i) - R̄_S) · (1 - ε) · π(1 - π) / β,

all probabilities under the current policy π_{t-1}, also for pooled trajectories that
an older policy sampled (the paper reuses them as if sampled now).

R̄_S, the baseline. Eq. 6 defines R̄_S = Σ_i R(τ_i) / (p^π(τ_i)·z_S) with
z_S = Σ_i 1/p^π(τ_i): an importance-weighted mean that leans on the least likely
trajectories (``baseline="importance"``). p^π(τ_i) is the product of the behaviour
probabilities of τ_i's actions under the current policy (the start and transition
densities are unknown and, not depending on Ψ, left out, as the authors did); the
weights are computed in log space, w_i = softmax_i(-log p^π(τ_i)). On long
trajectories the weights collapse onto the single least likely trajectory, so the
plain mean R̄_S = (1/M) Σ_i R(τ_i) is offered as ``baseline="mean"``.

Label scale. The authors' code divided every label by the largest |label|
(``label_scaling="max_abs"``, the default here). The paper's η = 1 presumes it:
unscaled, the labels are of order ΔR/M ≈ 1e-3 and η = 1 would barely move Ψ.
``label_scaling="none"`` keeps the labels as derived.

## The ranking objective (``objective="ranking"``)

The authors' earlier objective (their 2013 code, the AAAI-14 workshop PolicyBoost).
With L_i = log p^π(τ_i)/1000 under the current policy, J_ij = exp(-(L_i - L_j)(R_i - R_j)),
Jz_i = Σ_j J_ij, and for step t of τ_i with behaviour probability p_t (stored when
sampled) and reward r_t:

    y_it = [(Jz_i R_i - Σ_j J_ij R_j)/p_t + (Jz_i L_i - Σ_j J_ij L_j)·r_t] · p_t(1 - p_t),

all labels divided by their max |label| (this objective always rescales).

## Demonstrations (section 3.5)

Trajectories given as ``demonstrations`` enter Pool_best at initialisation and leave it
only when strictly beaten. They are data, not hyperparameters: :meth:`save` does not
store them. A demonstration's ``behaviour_probs`` are its recorded action
probabilities (1 for a human's choice).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from agents.base import (
    Callback,
    IterationRecord,
    Learner,
    check_choice,
    check_number,
    check_positive_int,
    check_seed,
)
from agents.pools import BestPool, ReservoirPool
from agents.potential import TreePotential
from agents.sampling import Trajectory, make_vector_env, sample_trajectories

OBJECTIVES = ("centralised", "ranking")
BASELINES = ("importance", "mean")
LABEL_SCALINGS = ("max_abs", "none")
INITIAL_POTENTIAL = 1.0  # Algorithm 1 line 2: Ψ0(s, a) = 1


def softmax(preferences: np.ndarray) -> np.ndarray:
    shifted = np.exp(preferences - preferences.max(axis=1, keepdims=True))
    return shifted / shifted.sum(axis=1, keepdims=True)


def behaviour_probabilities(policy: np.ndarray, epsilon: float) -> np.ndarray:
    """β = (1 - ε)·π + ε/|A|: the Gibbs policy with ε-greedy exploration."""
    return (1.0 - epsilon) * policy + epsilon / policy.shape[1]


def behaviour_probabilities_of(
    policy_probs: np.ndarray, epsilon: float, n_actions: int
) -> np.ndarray:
    """β(a_t|s_t) from π(a_t|s_t): the probability of the taken action, exploration included."""
    return (1.0 - epsilon) * policy_probs + epsilon / n_actions


def centralised_labels(
    trajectory_rewards: np.ndarray,
    action_probs: list[np.ndarray],
    epsilon: float,
    n_actions: int,
    baseline: str,
) -> list[np.ndarray]:
    """The labels of Eq. 6 with Eq. 3 (module docstring), unscaled, one array per trajectory.

    ``action_probs[i][t]`` is π(a_t|s_t) of trajectory i under the current policy.
    """
    m = len(trajectory_rewards)
    behaviour = [behaviour_probabilities_of(p, epsilon, n_actions) for p in action_probs]
    if baseline == "importance":
        # R̄_S of Eq. 6: weights 1/p^π(τ_i), normalised, computed in log space.
        log_p = np.array([np.log(b).sum() for b in behaviour])
        weights = softmax(-log_p[None, :])[0]
        mean_reward = float(weights @ trajectory_rewards)
    else:
        mean_reward = float(np.mean(trajectory_rewards))
    return [
        (reward - mean_reward) / m * (1.0 - epsilon) * p * (1.0 - p) / b
        for reward, p, b in zip(trajectory_rewards, action_probs, behaviour, strict=True)
    ]


def ranking_labels(
    trajectory_rewards: np.ndarray,
    log_probabilities: np.ndarray,
    behaviour_probs: list[np.ndarray],
    step_rewards: list[np.ndarray],
) -> list[np.ndarray]:
    """The authors' 2013 ranking-objective labels (module docstring), unscaled.

    ``log_probabilities[i]`` is log p^π(τ_i) under the current policy.
    """
    rewards = np.asarray(trajectory_rewards, dtype=np.float64)
    scaled_log_p = np.asarray(log_probabilities, dtype=np.float64) / 1000.0
    pair_weights = np.exp(
        -np.subtract.outer(scaled_log_p, scaled_log_p) * np.subtract.outer(rewards, rewards)
    )
    weight_sums = pair_weights.sum(axis=1)
    reward_terms = weight_sums * rewards - pair_weights @ rewards
    likelihood_terms = weight_sums * scaled_log_p - pair_weights @ scaled_log_p
    return [
        (reward_terms[i] / p + likelihood_terms[i] * r) * p * (1.0 - p)
        for i, (p, r) in enumerate(zip(behaviour_probs, step_rewards, strict=True))
    ]


@dataclass
class _Sample:
    """A trajectory in the training set, with Ψ on its states from ``n_trees`` trees."""

    trajectory: Trajectory
    preferences: np.ndarray | None
    n_trees: int


class PolicyBoost(Learner):
    """PolicyBoost, Algorithm 1, on LightGBM regression trees (see the module docstring).

    Hyperparameters, with the paper's defaults (section 4.2: "η = 1, ε = 0, tree
    depth = 100, and the pool size is 10 for both pools"; m = 50, section 4.1):

    - ``step_size`` η (> 0), the same for every iteration;
    - ``epsilon`` ε in [0, 1], ε-greedy exploration;
    - ``tree_depth``, LightGBM's ``max_depth`` (see :mod:`agents.potential`);
    - ``pool_best`` b and ``pool_uniform`` u, the pool sizes (>= 0);
    - ``n_trajectories`` m (>= 1), trajectories sampled per iteration;
    - ``objective``: ``"centralised"`` (Eq. 6, the paper) or ``"ranking"`` (the authors'
      2013 objective);
    - ``baseline``: R̄_S of Eq. 6, ``"mean"`` (default) or ``"importance"`` (Eq. 6 as
      written); the default is the plain mean because the importance-weighted one does
      not meet the learning floors (see the closing notes of the benchmark
      ``benchmarks/policyboost_speed.py``);
    - ``label_scaling``: ``"max_abs"`` (default, the authors' code) or ``"none"``;
    - ``min_leaf_fraction``: the smallest leaf of a tree, as a fraction of the training
      examples (see :mod:`agents.potential`; the paper does not state one);
    - ``num_threads``: LightGBM threads (1 is fastest for these data sizes on 2 cores);
    - ``demonstrations``: trajectories put into Pool_best at line 1 (section 3.5).
    """

    name: ClassVar[str] = "policyboost"

    def __init__(
        self,
        step_size: float = 1.0,
        epsilon: float = 0.0,
        tree_depth: int = 100,
        pool_best: int = 10,
        pool_uniform: int = 10,
        n_trajectories: int = 50,
        objective: str = "centralised",
        baseline: str = "mean",
        label_scaling: str = "max_abs",
        min_leaf_fraction: float = 0.005,
        num_threads: int = 1,
        demonstrations: list[Trajectory] | None = None,
    ):
        self.step_size = check_number("step_size", step_size, 0.0, open_low=True)
        self.epsilon = check_number("epsilon", epsilon, 0.0, 1.0)
        self.tree_depth = check_positive_int("tree_depth", tree_depth)
        self.pool_best = check_positive_int("pool_best", pool_best, minimum=0)
        self.pool_uniform = check_positive_int("pool_uniform", pool_uniform, minimum=0)
        self.n_trajectories = check_positive_int("n_trajectories", n_trajectories)
        self.objective = check_choice("objective", objective, OBJECTIVES)
        self.baseline = check_choice("baseline", baseline, BASELINES)
        self.label_scaling = check_choice("label_scaling", label_scaling, LABEL_SCALINGS)
        self.min_leaf_fraction = check_number(
            "min_leaf_fraction", min_leaf_fraction, 0.0, 1.0, open_low=True
        )
        self.num_threads = check_positive_int("num_threads", num_threads)
        self.demonstrations = list(demonstrations or [])
        if not all(isinstance(d, Trajectory) for d in self.demonstrations):
            raise TypeError("invalid demonstrations: expected a list of agents.sampling.Trajectory")
        self.potential: TreePotential | None = None
        self._default_rng: np.random.Generator | None = None

    def get_params(self) -> dict[str, Any]:
        return {
            "step_size": self.step_size,
            "epsilon": self.epsilon,
            "tree_depth": self.tree_depth,
            "pool_best": self.pool_best,
            "pool_uniform": self.pool_uniform,
            "n_trajectories": self.n_trajectories,
            "objective": self.objective,
            "baseline": self.baseline,
            "label_scaling": self.label_scaling,
            "min_leaf_fraction": self.min_leaf_fraction,
            "num_threads": self.num_threads,
        }

    # ----- the policy --------------------------------------------------------------

    def _require_potential(self) -> TreePotential:
        if self.potential is None:
            raise RuntimeError("the learner has no policy yet: call learn() or load() first")
        return self.potential

    def _new_potential(self, n_actions: int) -> TreePotential:
        return TreePotential(
            n_actions,
            initial_value=INITIAL_POTENTIAL,
            max_depth=self.tree_depth,
            min_leaf_fraction=self.min_leaf_fraction,
            num_threads=self.num_threads,
        )

    def action_probabilities(self, observations: np.ndarray) -> np.ndarray:
        preferences = self._require_potential().values(np.asarray(observations, dtype=np.float64))
        return behaviour_probabilities(softmax(preferences), self.epsilon)

    def greedy_actions(self, observations: np.ndarray) -> np.ndarray:
        preferences = self._require_potential().values(np.asarray(observations, dtype=np.float64))
        return preferences.argmax(axis=1)

    def _sampling_policy(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        preferences = self.potential.values(states)
        return behaviour_probabilities(softmax(preferences), self.epsilon), preferences

    # ----- Algorithm 1 -------------------------------------------------------------

    def learn(
        self, env: Any, iterations: int, seed: int, callback: Callback | None = None
    ) -> list[IterationRecord]:
        seed = check_seed(seed)
        iterations = check_positive_int("iterations", iterations)
        env = make_vector_env(env, self.n_trajectories)
        if not isinstance(env.single_action_space, spaces.Discrete):
            raise ValueError(
                f"invalid env action space {env.single_action_space}: PolicyBoost's Gibbs "
                "policy needs a Discrete action space"
            )
        n_actions = int(env.single_action_space.n)
        env_seed, action_seeds, tree_seeds, pool_seeds = np.random.SeedSequence(seed).spawn(4)
        action_rng = np.random.default_rng(action_seeds)
        tree_rng = np.random.default_rng(tree_seeds)
        self._default_rng = action_rng

        # Line 1: empty pools (the demonstrations go into Pool_best, section 3.5).
        best = BestPool(self.pool_best, score=lambda s: s.trajectory.trajectory_reward)
        uniform = ReservoirPool(self.pool_uniform, np.random.default_rng(pool_seeds))
        best.update(_Sample(d, None, 0) for d in self.demonstrations)
        # Line 2: Ψ0(s, a) = 1.
        self.potential = self._new_potential(n_actions)

        history: list[IterationRecord] = []
        env_steps = 0
        started = time.perf_counter()
        for iteration in range(1, iterations + 1):
            # Line 4: S_t, m trajectories sampled with π_{t-1} (ε-greedy).
            clock = time.perf_counter()
            sampled = sample_trajectories(
                env, self._sampling_policy, self.n_trajectories, action_rng,
                seed=int(env_seed.generate_state(1)[0]) if iteration == 1 else None,
            )
            fresh = [_Sample(t, t.preferences, self.potential.n_trees) for t in sampled]
            time_sampling = time.perf_counter() - clock

            # Line 5: gradient examples on S_t ∪ Pool_best ∪ Pool_uniform.
            clock = time.perf_counter()
            training = fresh + best.items + uniform.items
            labels = self._labels(training, n_actions)
            time_labels = time.perf_counter() - clock

            # Lines 6-7: fit h_t to the examples, Ψ_t = Ψ_{t-1} + η·h_t.
            clock = time.perf_counter()
            self.potential.fit_tree(
                np.concatenate([s.trajectory.states for s in training]),
                np.concatenate([s.trajectory.actions for s in training]),
                labels,
                step_size=self.step_size,
                seed=int(tree_rng.integers(0, 2**31 - 1)),
            )
            time_fit = time.perf_counter() - clock

            # Line 8: update the pools with S_t.
            best.update(fresh)
            uniform.update(fresh)

            lengths = np.array([t.length for t in sampled])
            returns = np.array([t.total_return for t in sampled])
            env_steps += int(lengths.sum())
            record = IterationRecord(
                iteration=iteration,
                env_steps=env_steps,
                mean_steps=float(lengths.mean()),
                std_steps=float(lengths.std()),
                mean_return=float(returns.mean()),
                std_return=float(returns.std()),
                mean_trajectory_reward=float(np.mean([t.trajectory_reward for t in sampled])),
                goal_rate=float(np.mean([t.reached_goal for t in sampled])),
                wall_time=time.perf_counter() - started,
                time_sampling=time_sampling,
                time_labels=time_labels,
                time_fit=time_fit,
            )
            history.append(record)
            if callback is not None:
                callback(record, self)
        return history

    def _current_preferences(self, sample: _Sample) -> np.ndarray:
        """Ψ_{t-1} on the sample's states, brought up to date from its cached value."""
        states = sample.trajectory.states
        if sample.preferences is None:
            sample.preferences = self.potential.values(states)
        elif sample.n_trees < self.potential.n_trees:
            sample.preferences = sample.preferences + self.potential.increment(
                states, since=sample.n_trees
            )
        sample.n_trees = self.potential.n_trees
        return sample.preferences

    def _labels(self, training: list[_Sample], n_actions: int) -> np.ndarray:
        """Line 5: one label per (s, a) of every training trajectory, concatenated."""
        rewards = np.array([s.trajectory.trajectory_reward for s in training])
        action_probs = []
        for sample in training:
            policy = softmax(self._current_preferences(sample))
            steps = np.arange(sample.trajectory.length)
            action_probs.append(policy[steps, sample.trajectory.actions])
        if self.objective == "centralised":
            labels = centralised_labels(
                rewards, action_probs, self.epsilon, n_actions, self.baseline
            )
            scale = self.label_scaling == "max_abs"
        else:
            log_p = np.array([
                np.log(behaviour_probabilities_of(p, self.epsilon, n_actions)).sum()
                for p in action_probs
            ])
            labels = ranking_labels(
                rewards, log_p,
                [s.trajectory.behaviour_probs for s in training],
                [s.trajectory.rewards for s in training],
            )
            scale = True
        flat = np.concatenate(labels)
        largest = np.abs(flat).max()
        if scale and largest > 0:
            flat = flat / largest
        return flat

    # ----- persistence -------------------------------------------------------------

    def _state(self) -> dict[str, Any]:
        potential = self._require_potential()
        return {"n_actions": potential.n_actions, "model": potential.model_string()}

    def _restore(self, state: dict[str, Any]) -> None:
        self.potential = self._new_potential(int(state["n_actions"]))
        self.potential.load_model_string(state["model"])
