"""NPPG, non-parametric policy gradient (Kersting & Driessens 2008; paper section 2.3).

The policy is g(Ψ(s, ·)) for a potential Ψ = Σ_t η_t h_t of LightGBM regression trees,
the same merged potential as PolicyBoost's (:mod:`agents.trees.potential`), from Ψ0 = 0. It
differs from PolicyBoost in its gradient: the policy gradient theorem's

    ∇_Ψ ρ(π_Ψ) = ∫ d^π(s) Σ_a Q^π(s, a) ∇_Ψ π_Ψ(a|s) ds        (section 2.3)

estimated point-wise on the state-action pairs of the current iteration's trajectories
only (no pools):

    grad(s_t, a_t) = Q̂(s_t, a_t) · ∂π(a_t|s_t)/∂Ψ(s_t, a_t)
                   = Q̂(s_t, a_t) · π(a_t|s_t)(1 - π(a_t|s_t))    (Eq. 3, Gibbs policy)

with Q̂(s_t, a_t) = Σ_{k >= t} r_k, the undiscounted (γ = 1) reward-to-go of the
trajectory, and π the current Gibbs policy (without exploration). Then h_t is a
least-squares tree fitted to these examples and Ψ_t = Ψ_{t-1} + η_t h_t with
η_t = η/√t for the t-th tree.

Sampling from d^π. Only the last ⌈``stationary_rate``·H⌉ steps of each trajectory
give examples (H the env's horizon): the first steps of a trajectory that runs to the
time limit are a burn-in from the start distribution, not the stationary one. A
trajectory shorter than that contributes all its steps. This is the authors' "stationary
rate" (0.7, 0.3, 0.5 for Mountain Car, Acrobot, Corridor).

Exploration. The trajectories are sampled ε-greedily, β = (1 - ε)·π + ε/|A|, and the
sampler stores β(a_t|s_t) of every action taken (``Trajectory.behaviour_probs``). The
labels use π as NPPG does (no importance correction).

## Policy families
The labels see the policy only through its family's ``gradient(preferences, actions)``,
∂π(a_t|s_t)/∂Ψ at the taken actions (:mod:`agents.policies`): Eq. 3 for the Gibbs family
here, Eq. 4 for the Gaussian family of continuous actions.
"""

from __future__ import annotations

import math
import time
from typing import Any, ClassVar

import numpy as np

from agents.policies import DifferentiableFamily
from agents.tree_policy import TreePolicyLearner
from pb_core.checks import check_number, check_positive_int
from pb_core.trajectory import Trajectory


def reward_to_go(rewards: np.ndarray) -> np.ndarray:
    """Q̂_t = Σ_{k >= t} r_k (γ = 1)."""
    return np.cumsum(rewards[::-1])[::-1]


def nppg_examples(
    trajectories: list[Trajectory],
    stationary_rate: float,
    family: DifferentiableFamily,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The point-wise gradient examples (states, actions, labels) of the module docstring.

    Each trajectory's ``preferences`` must hold Ψ of the current policy on its states
    (the sampler records them).
    """
    states, actions, labels = [], [], []
    for t in trajectories:
        keep = min(t.length, math.ceil(stationary_rate * t.horizon))
        steps = slice(t.length - keep, t.length)
        q_hat = reward_to_go(t.rewards)[steps]
        gradient = family.gradient(t.preferences[steps], t.actions[steps])
        states.append(t.states[steps])
        actions.append(t.actions[steps])
        labels.append(q_hat.reshape(-1, *[1] * (gradient.ndim - 1)) * gradient)
    return np.concatenate(states), np.concatenate(actions), np.concatenate(labels)


class NPPG(TreePolicyLearner):
    """NPPG on LightGBM regression trees, discrete or continuous actions (module docstring).

    Hyperparameters. The paper tuned NPPG per domain (section 4.2; the named
    configurations in ``agents/configs/nppg.toml``); the constructor defaults are its
    Mountain Car setting, the domain it lists first:

    - ``step_size`` η > 0 (0.1): the t-th tree gets η/√t;
    - ``epsilon`` ε in [0, 1] (0.2), ε-greedy exploration;
    - ``sampling``: ``"gibbs"`` (draws from the Gibbs policy) or ``"greedy"`` (argmax Ψ,
      ties uniform: the authors' sampler, :class:`agents.policies.GibbsFamily`; for
      continuous actions :mod:`agents.tree_policy`);
    - ``width`` σ > 0 (0.05): the Gaussian width of continuous actions (section 4.3);
    - ``stationary_rate`` in (0, 1] (0.7): the share of the horizon whose last steps
      give examples;
    - ``n_trajectories`` m (50), sampled per iteration;
    - ``tree_depth`` (100), ``min_leaf_fraction`` (0.005), ``prune_fraction`` (0),
      ``num_threads`` (1): the trees, with PolicyBoost's defaults (:mod:`agents.trees.potential`);
    - ``action_features`` (None): as PolicyBoost's (:mod:`agents.tree_policy`).
    """

    name: ClassVar[str] = "nppg"
    initial_potential: ClassVar[float] = 0.0  # Ψ = Σ_t h_t, nothing before the first tree
    random_streams: ClassVar[int] = 1  # tree building

    def __init__(
        self,
        step_size: float = 0.1,
        epsilon: float = 0.2,
        sampling: str = "gibbs",
        width: float = 0.05,
        stationary_rate: float = 0.7,
        n_trajectories: int = 50,
        tree_depth: int = 100,
        min_leaf_fraction: float = 0.005,
        prune_fraction: float = 0.0,
        action_features: str | list[list[int]] | None = None,
        num_threads: int = 1,
    ):
        self.step_size = check_number("step_size", step_size, 0.0, open_low=True)
        self._set_tree_hyperparameters(
            epsilon, sampling, width, tree_depth, min_leaf_fraction, prune_fraction,
            action_features, num_threads,
        )
        self.stationary_rate = check_number(
            "stationary_rate", stationary_rate, 0.0, 1.0, open_low=True
        )
        self.n_trajectories = check_positive_int("n_trajectories", n_trajectories)

    # ----- learning ----------------------------------------------------------------

    def _start(self, env: Any, rngs: list[np.random.Generator]) -> None:
        (self._tree_rng,) = rngs
        super()._start(env, rngs)

    def _update(self, sampled: list[Trajectory]) -> tuple[float, float]:
        """Fit the t-th tree to this iteration's gradient examples, with step η/√t."""
        clock = time.perf_counter()
        states, actions, labels = nppg_examples(sampled, self.stationary_rate, self.family)
        time_labels = time.perf_counter() - clock

        clock = time.perf_counter()
        tree_index = self.potential.n_trees + 1
        self._fit_tree(
            states, actions, labels,
            step_size=self.step_size / math.sqrt(tree_index),
            seed=int(self._tree_rng.integers(0, 2**31 - 1)),
        )
        return time_labels, time.perf_counter() - clock
