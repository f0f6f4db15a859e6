"""PolicyBoost (Algorithm 1 of "Boosting Nonparametric Policies"), discrete and continuous
actions.

Over discrete actions the policy is a Gibbs (softmax) distribution over a potential
Ψ(s, ·) that is an additive model of LightGBM regression trees (:mod:`agents.trees.potential`),
with ε-greedy exploration:

    π(a|s) = exp Ψ(s, a) / Σ_b exp Ψ(s, b),      β(a|s) = (1 - ε)·π(a|s) + ε/|A|

where β is the behaviour policy that samples the trajectories (line 4). Over continuous
actions it is a Gaussian around Ψ(s) in R^k (section "Continuous actions" below;
:mod:`agents.tree_policy`).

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

Label scale, for either objective. The authors' code divided every label by the
largest |label| of the iteration (``label_scaling="max_abs"``). The paper's η = 1
presumes a rescaling: unscaled, the labels are of order ΔR/M ≈ 1e-3 and η = 1 would
barely move Ψ. ``label_scaling="running_max"`` divides by the largest |label| of the
run so far instead: the first informative iteration sets the unit, and later labels
keep their size relative to it, so the steps shrink as the trajectories come to agree
(the per-iteration maximum blows their last differences, noise included, back up to
full size). ``label_scaling="none"`` keeps the labels as derived.

## The ranking objective (``objective="ranking"``)

The authors' earlier objective (their 2013 code, the AAAI-14 workshop PolicyBoost).
With L_i = log p^π(τ_i)/1000 under the current policy, J_ij = exp(-(L_i - L_j)(R_i - R_j)),
Jz_i = Σ_j J_ij, and for step t of τ_i with behaviour probability p_t (stored when
sampled) and reward r_t:

    y_it = [(Jz_i R_i - Σ_j J_ij R_j)/p_t + (Jz_i L_i - Σ_j J_ij L_j)·r_t] · p_t(1 - p_t),

then scaled as ``label_scaling`` says (the authors' code: by the max |label|).

The step rewards r_t of the likelihood term are taken in units of the training set's
largest |r_t|. On the classic domains that unit is 1, so the labels are the authors'
exactly (their rewards are ±1). Ms. Pac-Man's rewards are points, 10 to 1,600, while
R(τ) = score/H stays below 1: in points the likelihood term outweighs the reward term by
up to three orders of magnitude at the steps that score, max-abs scaling leaves every
other step's label near 0, and the mean score fell from 1,425 to about 1,050 over 50
iterations; in those units it rose to about 1,850 by iteration 30 (seed 0, m = 50,
``benchmarks/pacman_demos.py``). On the helicopter the term vanishes anyway (L_i = 0).

## Continuous actions (section 4.3, the helicopter)

The potential is one additive model per action dimension, Ψ_k(s) from Ψ0 = 0, and the
policy a Gaussian of width σ (``width``, the paper's δ = 0.05) per dimension,
π(a|s) = Π_k N(a_k; Ψ_k(s), σ²), its samples clipped to the action box. The same
pools, objectives and label scalings apply, with labels per dimension, one tree per
dimension per iteration:

- centralised (Eq. 6 with Eq. 4): y_itk = (1/M)·(R(τ_i) - R̄_S)·∂ log β(a_t|s_t)/∂Ψ_k,
  which is (1/M)·(R(τ_i) - R̄_S)·(a_tk - Ψ_k(s_t))/σ² at ε = 0;
- ranking: the discrete label with p_t = 1 and its factor (1 - p_t) replaced by
  ∂ log π(a_t|s_t)/∂Ψ_k = (a_tk - Ψ_k(s_t))/σ², as the authors' code did, except that
  theirs has 2(a_tk - Ψ_k)/σ² from its density exp(-(a - Ψ)²/σ²); ours is the
  normalised density of what is sampled (:class:`agents.policies.GaussianFamily`), a
  factor of 2 that max-abs scaling removes. Every L_i is 0, as in the authors' code
  (its trajectory probability is the constant 1), so J_ij = 1, the likelihood term
  vanishes, and the label is M·(R(τ_i) - R̄)·(a_tk - Ψ_k(s_t))/σ² before scaling. That
  is a choice, measured: with the true log densities L_i grows by about 8 nats per
  step, and its term multiplies the reward of the step, which on the helicopter is the
  crash penalty -1748.78·(6000 - k) at the last one: those labels are about 10^5 times
  the others, max-abs scaling zeroes everything else, and hovering stays at 6 steps
  over 15 iterations.
- the scalings take one largest magnitude over all dimensions' labels, as the
  authors' code did.

log p^π(τ_i), in the baseline of Eq. 6, sums the log densities of the taken actions
under the current policy. With ``sampling="greedy"`` the first iteration's actions are
uniform in the box, as the authors' code drew them before the first tree
(:mod:`agents.tree_policy`).

## Demonstrations (section 3.5)

Trajectories given as ``demonstrations`` enter Pool_best at initialisation and leave it
only when strictly beaten. They are data, not hyperparameters: :meth:`save` does not
store them. They must be episodes of the env learned on (its observation shape, its
actions, its horizon and scoring), which ``learn`` checks before it samples anything
(:func:`agents.spaces.check_demonstrations`). In the ranking objective each step's p_t
is the probability the sampler stored; a demonstration was not sampled by the learner,
and a person's recorded probability is 1, which would zero its labels (the factor
p_t(1 - p_t)), so a demonstration's p_t is π(a_t|s_t) under the current policy, what
the authors' greedy sampler would store for that action now. Eq. 6 reads no stored
probability.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from agents.policies import softmax
from agents.pools import BestPool, ReservoirPool
from agents.spaces import check_demonstrations, check_trajectories
from agents.tree_policy import TreePolicyLearner
from pb_core.checks import check_choice, check_number, check_positive_int
from pb_core.trajectory import Trajectory

AUTO_MIN_LEAF_FRACTIONS = {"gibbs": 0.002, "gaussian": 0.25}
"""``min_leaf_fraction="auto"`` by policy family: the best of the ablation study over
discrete actions (``benchmarks/policyboost_study.py``), and over continuous actions the
leaves that let the helicopter learn (``benchmarks/helicopter.py``; leaves of 0.2% keep
it hovering about 8 steps)."""

OBJECTIVES = ("centralised", "ranking")
BASELINES = ("importance", "mean")
LABEL_SCALINGS = ("max_abs", "running_max", "none")


def centralised_labels(
    trajectory_rewards: np.ndarray,
    log_probabilities: np.ndarray,
    log_gradients: list[np.ndarray],
    baseline: str,
) -> list[np.ndarray]:
    """The labels of Eq. 6 (module docstring), unscaled, one array per trajectory.

    ``log_probabilities[i]`` is log p^π(τ_i) and ``log_gradients[i]`` holds
    ∂ log β(a_t|s_t)/∂Ψ for every step of trajectory i (``(n,)``, or ``(n, k)`` per action
    dimension), both under the current policy (Eq. 3 or Eq. 4).
    """
    m = len(trajectory_rewards)
    if baseline == "importance":
        # R̄_S of Eq. 6: weights 1/p^π(τ_i), normalised, computed in log space.
        log_p = np.asarray(log_probabilities, dtype=np.float64)
        weights = softmax(-log_p[None, :])[0]
        mean_reward = float(weights @ trajectory_rewards)
    else:
        mean_reward = float(np.mean(trajectory_rewards))
    return [
        (reward - mean_reward) / m * gradient
        for reward, gradient in zip(trajectory_rewards, log_gradients, strict=True)
    ]


def ranking_labels(
    trajectory_rewards: np.ndarray,
    log_probabilities: np.ndarray,
    behaviour_probs: list[np.ndarray],
    step_rewards: list[np.ndarray],
    log_gradients: list[np.ndarray] | None = None,
) -> list[np.ndarray]:
    """The authors' 2013 ranking-objective labels (module docstring), unscaled.

    ``log_probabilities[i]`` is log p^π(τ_i) under the current policy. With
    ``log_gradients`` (continuous actions: ∂ log π(a_t|s_t)/∂Ψ_k, ``(n, k)`` per
    trajectory) the labels are the continuous form, p_t = 1 and (1 - p_t) replaced by
    the gradient; ``behaviour_probs`` is then unused.
    """
    rewards = np.asarray(trajectory_rewards, dtype=np.float64)
    # The step rewards in units of the largest |r_t| (module docstring): 1 on ±1 rewards.
    unit = max((float(np.abs(r).max()) for r in step_rewards if len(r)), default=0.0)
    if unit > 0:
        step_rewards = [r / unit for r in step_rewards]
    scaled_log_p = np.asarray(log_probabilities, dtype=np.float64) / 1000.0
    pair_weights = np.exp(
        -np.subtract.outer(scaled_log_p, scaled_log_p) * np.subtract.outer(rewards, rewards)
    )
    weight_sums = pair_weights.sum(axis=1)
    reward_terms = weight_sums * rewards - pair_weights @ rewards
    likelihood_terms = weight_sums * scaled_log_p - pair_weights @ scaled_log_p
    if log_gradients is not None:
        return [
            (reward_terms[i] + likelihood_terms[i] * r)[:, None] * gradient
            for i, (r, gradient) in enumerate(zip(step_rewards, log_gradients, strict=True))
        ]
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
    demonstration: bool = False


class PolicyBoost(TreePolicyLearner):
    """PolicyBoost, Algorithm 1, on LightGBM regression trees (see the module docstring).

    Hyperparameters. The defaults are the ``default`` configuration of
    ``agents/configs/policyboost.toml``: the paper's stated settings (section 4.2: "η = 1,
    ε = 0, tree depth = 100"; m = 50, section 4.1) and, for what the paper leaves open or
    what did better in the ablation study (``benchmarks/policyboost_study.py``, paper
    protocol, greedy evaluation at iteration 100 as a ratio to the optimum on Corridor
    World, Mountain Car, Acrobot), its choices:

    - the authors' ranking objective and greedy sampler (5 seeds: 1.28x, 1.24x, 3.59x,
      where Eq. 6 with the plain mean on Gibbs draws gives 1.24x, 1.84x, 4.39x and drifts
      back up on Acrobot after iteration 50);
    - leaves of at least 0.2% of the examples (1.20x, 1.44x, 2.26x);
    - Pool_best of 10 and no Pool_uniform, where the paper states 10 for both (10 seeds:
      1.02x, 1.19x, 2.27x against 1.31x, 1.77x, 2.40x with both pools): the reservoir's
      old trajectories, reused as if the current policy had sampled them, hold it back.

    ``config="paper"`` is Algorithm 1 as written, ``config="authors"`` what the authors'
    code ran.

    - ``step_size`` η (> 0), the same for every iteration;
    - ``epsilon`` ε in [0, 1], ε-greedy exploration (a uniformly random action; in the
      box for continuous actions);
    - ``sampling``: how line 4 draws actions, ``"gibbs"`` (from the Gibbs policy, as the
      paper writes it) or ``"greedy"`` (argmax Ψ, ties uniform, as the authors' code
      ran; see :class:`agents.policies.GibbsFamily` for what each stores as p_t, and
      :mod:`agents.tree_policy` for continuous actions);
    - ``width`` σ > 0, the Gaussian width of continuous actions (the paper's δ = 0.05,
      section 4.3; unused for discrete actions);
    - ``tree_depth``, LightGBM's ``max_depth`` (see :mod:`agents.trees.potential`);
    - ``pool_best`` b and ``pool_uniform`` u, the pool sizes (>= 0);
    - ``n_trajectories`` m (>= 1), trajectories sampled per iteration;
    - ``objective``: ``"centralised"`` (Eq. 6, the paper) or ``"ranking"`` (the authors'
      2013 objective);
    - ``baseline``: R̄_S of Eq. 6 (``objective="centralised"``), ``"mean"`` or
      ``"importance"`` (Eq. 6 as written, which leans on the least likely trajectories);
    - ``label_scaling``: ``"max_abs"`` (the authors' code: by the iteration's largest
      label), ``"running_max"`` (by the run's largest label so far) or ``"none"``;
    - ``min_leaf_fraction``: the smallest leaf of a tree, as a fraction of the training
      examples (see :mod:`agents.trees.potential`; the paper does not state one), or ``"auto"``
      (the default): the policy family's, :data:`AUTO_MIN_LEAF_FRACTIONS`, 0.002 for the
      Gibbs policy over discrete actions and 0.25 for the Gaussian over a ``Box``, whose
      labels are noisy example by example (``agents/configs/policyboost.toml``), so that
      one configuration serves every env;
    - ``prune_fraction`` in [0, 0.9]: the share of each tree's examples held out for
      reduced-error pruning (:mod:`agents.trees.pruning`; 0: no pruning; the authors' WEKA
      REPTrees held out a third);
    - ``action_features``: None, ``"env"`` or one list of state columns per action, the
      block of features about that action (:mod:`agents.tree_policy`; None: the rows are
      the state and the action, as the paper's);
    - ``num_threads``: LightGBM threads (1 is fastest for these data sizes on 2 cores);
    - ``demonstrations``: trajectories put into Pool_best at line 1 (section 3.5).

    Algorithm 1 line by line: lines 1-2 are :meth:`_start`, line 4 is the sampling of
    :meth:`agents.base.BatchLearner._iteration` (:func:`agents.base.sample_trajectories`),
    lines 5-8 are :meth:`_update`.
    """

    name: ClassVar[str] = "policyboost"
    auto_min_leaf_fractions: ClassVar[dict[str, float]] = AUTO_MIN_LEAF_FRACTIONS
    data_arguments: ClassVar[tuple[str, ...]] = ("demonstrations",)
    initial_potential: ClassVar[float] = 1.0  # Algorithm 1 line 2: Ψ0(s, a) = 1
    random_streams: ClassVar[int] = 2  # tree building, the reservoir

    def __init__(
        self,
        step_size: float = 1.0,
        epsilon: float = 0.0,
        sampling: str = "greedy",
        width: float = 0.05,
        tree_depth: int = 100,
        pool_best: int = 10,
        pool_uniform: int = 0,
        n_trajectories: int = 50,
        objective: str = "ranking",
        baseline: str = "mean",
        label_scaling: str = "max_abs",
        min_leaf_fraction: float | str = "auto",
        prune_fraction: float = 0.0,
        action_features: str | list[list[int]] | None = None,
        num_threads: int = 1,
        demonstrations: list[Trajectory] | None = None,
    ):
        self.step_size = check_number("step_size", step_size, 0.0, open_low=True)
        self._set_tree_hyperparameters(
            epsilon, sampling, width, tree_depth, min_leaf_fraction, prune_fraction,
            action_features, num_threads,
        )
        self.pool_best = check_positive_int("pool_best", pool_best, minimum=0)
        self.pool_uniform = check_positive_int("pool_uniform", pool_uniform, minimum=0)
        self.n_trajectories = check_positive_int("n_trajectories", n_trajectories)
        self.objective = check_choice("objective", objective, OBJECTIVES)
        self.baseline = check_choice("baseline", baseline, BASELINES)
        self.label_scaling = check_choice("label_scaling", label_scaling, LABEL_SCALINGS)
        self.demonstrations = check_trajectories(demonstrations)
        self._best: BestPool | None = None
        self._uniform: ReservoirPool | None = None

    # ----- Algorithm 1 -------------------------------------------------------------

    def _check_env(self, env: Any) -> None:
        """The spaces (:class:`~agents.tree_policy.TreePolicyLearner`), then the
        demonstrations: episodes of this env (:func:`agents.spaces.check_demonstrations`)."""
        super()._check_env(env)
        check_demonstrations(self.demonstrations, env)

    def _start(self, env: Any, rngs: list[np.random.Generator]) -> None:
        tree_rng, pool_rng = rngs
        self._tree_rng = tree_rng
        # Line 1: empty pools (the demonstrations go into Pool_best, section 3.5).
        self._best = BestPool(self.pool_best, score=lambda s: s.trajectory.trajectory_reward)
        self._uniform = ReservoirPool(self.pool_uniform, pool_rng)
        self._best.update(_Sample(d, None, 0, demonstration=True) for d in self.demonstrations)
        self._label_unit = 0.0  # the largest |label| so far (label_scaling="running_max")
        # Line 2: Ψ0(s, a) = 1.
        super()._start(env, rngs)

    def _update(self, sampled: list[Trajectory]) -> tuple[float, float]:
        """Lines 5-8 for S_t, the m trajectories that line 4 sampled with π_{t-1}."""
        fresh = [_Sample(t, t.preferences, self.potential.n_trees) for t in sampled]

        # Line 5: gradient examples on S_t ∪ Pool_best ∪ Pool_uniform.
        clock = time.perf_counter()
        training = fresh + self._best.items + self._uniform.items
        labels = self._labels(training)
        time_labels = time.perf_counter() - clock

        # Lines 6-7: fit h_t to the examples, Ψ_t = Ψ_{t-1} + η·h_t.
        clock = time.perf_counter()
        self._fit_tree(
            np.concatenate([s.trajectory.states for s in training]),
            np.concatenate([s.trajectory.actions for s in training]),
            labels,
            step_size=self.step_size,
            seed=int(self._tree_rng.integers(0, 2**31 - 1)),
        )
        time_fit = time.perf_counter() - clock

        # Line 8: update the pools with S_t.
        self._best.update(fresh)
        self._uniform.update(fresh)
        return time_labels, time_fit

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

    def _labels(self, training: list[_Sample]) -> np.ndarray:
        """Line 5: one label per (s, a) of every training trajectory, concatenated (per
        action dimension for continuous actions, ``(N, k)``)."""
        rewards = np.array([s.trajectory.trajectory_reward for s in training])
        # The ranking objective over continuous actions takes every log p^π(τ_i) as 0,
        # as the authors' code did (module docstring).
        constant_paths = self.continuous and self.objective == "ranking"
        log_p, log_gradients, stored = [], [], []
        for sample in training:
            preferences = self._current_preferences(sample)
            actions = sample.trajectory.actions
            stored.append(
                self.family.policy_probabilities(preferences, actions)
                if sample.demonstration and not self.continuous
                else sample.trajectory.behaviour_probs
            )
            if not constant_paths:
                log_p.append(self.family.log_behaviour(preferences, actions).sum())
            if self.objective == "centralised" or self.continuous:
                log_gradients.append(self.family.log_gradient(preferences, actions))
        if constant_paths:
            log_p = [0.0] * len(training)
        if self.objective == "centralised":
            labels = centralised_labels(rewards, np.array(log_p), log_gradients, self.baseline)
        else:
            labels = ranking_labels(
                rewards, np.array(log_p), stored,
                [s.trajectory.rewards for s in training],
                log_gradients if self.continuous else None,
            )
        flat = np.concatenate(labels)
        largest = float(np.abs(flat).max())
        if self.label_scaling == "running_max":
            self._label_unit = max(self._label_unit, largest)
            return flat / self._label_unit if self._label_unit > 0 else flat
        if self.label_scaling == "max_abs" and largest > 0:
            return flat / largest
        return flat
