"""Policy families: what a learner's policy is, given its preferences at a batch of states.

A learner holds preferences — Ψ(s, ·) of a tree potential, a table row, Q(s, ·) — and a
family turns them into the policy. The sampler, the gradient labels and ``act`` all go
through the family, so there is one sampler, and Eq. 3 / Eq. 4 are written once.

Every family offers, for preferences ``(n, ·)`` of n states:

- ``sample(preferences, rng)``: actions drawn from the behaviour policy β (the policy as
  sampled, exploration included), and the probability stored with each step (β of the
  drawn action; a density for continuous actions);
- ``probabilities(preferences, actions)``: β(a_t|s_t) of given actions;
- ``greedy(preferences, tie_uniforms)``: the deterministic action, the policy's mode
  (``protocol.md``), and which rows were ties: where several discrete actions share the
  maximal preference (to the last bit), row i takes the k-th of its c maximisers, k =
  floor(u_i · c), u_i its uniform in [0, 1), so that a tie is broken uniformly at random
  by whoever draws the uniforms (the evaluation: from each episode's own seed);
- ``distribution(preferences)``: β(·|s), ``(n, n_actions)`` (discrete families only).

A :class:`DifferentiableFamily` (the policy-gradient learners') adds the derivatives with
respect to the preferences, at the taken actions:

- ``policy_probabilities(preferences, actions)``: π(a_t|s_t), the policy without
  exploration;
- ``gradient(preferences, actions)``: ∂π(a_t|s_t)/∂Ψ (Eq. 3, Eq. 4);
- ``log_gradient(preferences, actions)``: ∂ log β(a_t|s_t)/∂Ψ, the factor of Eq. 6;
- ``log_behaviour(preferences, actions)``: log β(a_t|s_t), whose sum over a trajectory is
  the log p^π(τ) of Eq. 6 and of the ranking objective.

Random draws: one uniform per row for a discrete family (inverse CDF), one standard
normal per action dimension and row for the Gaussian, from the generator given.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numba
import numpy as np
from gymnasium import spaces

from pb_core.checks import check_choice


def softmax(preferences: np.ndarray) -> np.ndarray:
    """exp Ψ / Σ exp Ψ over the last axis, shifted by the maximum for stability."""
    shifted = np.exp(preferences - preferences.max(axis=1, keepdims=True))
    return shifted / shifted.sum(axis=1, keepdims=True)


def draw_categorical(distribution: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One action per row of ``distribution`` ``(n, A)`` by inverse CDF, one uniform per row."""
    cumulative = np.cumsum(distribution, axis=1)
    u = rng.random(len(distribution))[:, None] * cumulative[:, -1:]
    return np.minimum((u >= cumulative).sum(axis=1), distribution.shape[1] - 1)


def is_bounded_vector_box(space: spaces.Space) -> bool:
    """Whether ``space`` is a continuous action space a Gaussian family covers: a
    one-dimensional ``Box`` with finite bounds."""
    return (
        isinstance(space, spaces.Box)
        and len(space.shape) == 1
        and bool(np.all(np.isfinite(space.low)))
        and bool(np.all(np.isfinite(space.high)))
    )


class PolicyFamily(ABC):
    """A policy over preferences (module docstring)."""

    @abstractmethod
    def sample(
        self, preferences: np.ndarray, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """(actions, stored probabilities) for a batch."""

    @abstractmethod
    def probabilities(self, preferences: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """β(a_t|s_t) of the given actions."""

    @abstractmethod
    def greedy(
        self, preferences: np.ndarray, tie_uniforms: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(the deterministic action of every row, whether the row's mode was a tie),
        ties broken by each row's uniform (module docstring)."""


class DiscreteFamily(PolicyFamily):
    """A family over ``n_actions`` discrete actions, given by its full distribution β(·|s)."""

    @abstractmethod
    def distribution(self, preferences: np.ndarray) -> np.ndarray:
        """β(·|s), shape ``(n, n_actions)``."""

    def sample(
        self, preferences: np.ndarray, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        behaviour = self.distribution(preferences)
        drawn = draw_categorical(behaviour, rng)
        return drawn, behaviour[np.arange(len(drawn)), drawn]

    def probabilities(self, preferences: np.ndarray, actions: np.ndarray) -> np.ndarray:
        return self.distribution(preferences)[np.arange(len(actions)), actions]

    def greedy(
        self, preferences: np.ndarray, tie_uniforms: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """argmax of the preferences, a tie broken by the row's uniform."""
        preferences = np.ascontiguousarray(preferences, dtype=np.float64)
        uniforms = np.asarray(tie_uniforms, dtype=np.float64)
        if uniforms.shape != (len(preferences),):
            raise ValueError(
                f"invalid tie_uniforms of shape {uniforms.shape}: expected one uniform per "
                f"row, ({len(preferences)},)"
            )
        actions, _, maximisers = _greedy_actions(preferences, uniforms)
        return actions, maximisers > 1


class DifferentiableFamily(PolicyFamily):
    """A family whose probabilities are differentiable in the preferences (module docstring)."""

    @abstractmethod
    def policy_probabilities(self, preferences: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """π(a_t|s_t), without exploration."""

    @abstractmethod
    def gradient(self, preferences: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """∂π(a_t|s_t)/∂Ψ at the taken actions."""

    @abstractmethod
    def log_gradient(self, preferences: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """∂ log β(a_t|s_t)/∂Ψ at the taken actions."""

    @abstractmethod
    def log_behaviour(self, preferences: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """log β(a_t|s_t) of the differentiable policy with its exploration, the factors of
        log p^π(τ) that depend on Ψ (Eq. 6)."""


SAMPLINGS = ("gibbs", "greedy")


class GibbsFamily(DiscreteFamily, DifferentiableFamily):
    """The Gibbs (softmax) policy with ε-greedy exploration (paper, section 2.3):

        π(a|s) = exp Ψ(s, a) / Σ_b exp Ψ(s, b).

    How actions are drawn, ``sampling``:

    - ``"gibbs"`` (the paper's text): a ~ β = (1 - ε)·π + ε/|A|; the stored probability
      of each step is β(a_t|s_t), the probability with which a_t was drawn.
    - ``"greedy"`` (the authors' code): with probability 1 - ε, argmax_a Ψ(s, a) with
      ties broken uniformly at random (so a uniformly random action while Ψ is
      constant, before the first tree); with probability ε, a uniformly random action.
      The stored probability is π(a_t|s_t), the Gibbs probability of the action taken,
      not the probability with which it was chosen, as the authors' code stored it. The
      behaviour distribution (``distribution``, ``probabilities``) is then the true
      choice distribution: (1 - ε) split evenly among the maximisers, plus ε/|A|.

    Draws: ``"gibbs"`` takes one uniform per row; ``"greedy"`` one uniform per row for the
    tie-break and, when ε > 0, first one per row for the exploration coin and one for the
    random action.

    The derivatives are those of the Gibbs policy with ε-greedy exploration under either
    sampling (the labels treat a greedy sampler's trajectories as the Gibbs policy's, as
    the authors did), with respect to Ψ(s_t, a_t) of the taken action:

        ∂π(a_t|s_t)/∂Ψ(s_t, a_t) = π(1 - π)                          (Eq. 3)
        ∂ log β(a_t|s_t)/∂Ψ(s_t, a_t) = (1 - ε)·π(1 - π)/β,   β = (1 - ε)·π + ε/|A|,

    which is 1 - π at ε = 0.
    """

    def __init__(self, epsilon: float = 0.0, sampling: str = "gibbs"):
        self.epsilon = float(epsilon)
        self.sampling = check_choice("sampling", sampling, SAMPLINGS)

    def distribution(self, preferences: np.ndarray) -> np.ndarray:
        if self.sampling == "greedy":
            return EpsilonGreedyFamily(self.epsilon).distribution(preferences)
        return self.explore(softmax(preferences))

    def sample(
        self, preferences: np.ndarray, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        if self.sampling == "gibbs":
            return super().sample(preferences, rng)
        n, n_actions = preferences.shape
        exploring = rng.random(n) < self.epsilon if self.epsilon > 0 else None
        random_actions = rng.integers(0, n_actions, size=n) if self.epsilon > 0 else None
        preferences = np.ascontiguousarray(preferences, dtype=np.float64)
        actions, top, _ = _greedy_actions(preferences, rng.random(n))
        if exploring is not None:
            actions = np.where(exploring, random_actions, actions)
        # π(a_t|s_t) as softmax computes it, for the taken actions only (the same floats).
        shifted = np.exp(preferences - top[:, None])
        return actions, shifted[np.arange(n), actions] / shifted.sum(axis=1)

    def explore(self, policy: np.ndarray) -> np.ndarray:
        """β from π for whole distributions ``(n, A)``."""
        return self.behaviour_of(policy, policy.shape[1])

    def policy_probabilities(self, preferences: np.ndarray, actions: np.ndarray) -> np.ndarray:
        return softmax(preferences)[np.arange(len(actions)), actions]

    def behaviour_of(self, policy_probs: np.ndarray, n_actions: int) -> np.ndarray:
        """β(a_t|s_t) = (1 - ε)·π(a_t|s_t) + ε/|A|, the Gibbs behaviour of Eq. 6."""
        return (1.0 - self.epsilon) * policy_probs + self.epsilon / n_actions

    def gradient(self, preferences: np.ndarray, actions: np.ndarray) -> np.ndarray:
        chosen = self.policy_probabilities(preferences, actions)
        return chosen * (1.0 - chosen)

    def log_gradient(self, preferences: np.ndarray, actions: np.ndarray) -> np.ndarray:
        return self.log_gradient_of(
            self.policy_probabilities(preferences, actions), preferences.shape[1]
        )

    def log_behaviour(self, preferences: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """log of the Gibbs behaviour (1 - ε)·π + ε/|A| under either sampling (the labels
        treat a greedy sampler's trajectories as the Gibbs policy's)."""
        return np.log(
            self.behaviour_of(self.policy_probabilities(preferences, actions), preferences.shape[1])
        )

    def log_gradient_of(self, policy_probs: np.ndarray, n_actions: int) -> np.ndarray:
        """∂ log β/∂Ψ from π(a_t|s_t) already computed."""
        behaviour = self.behaviour_of(policy_probs, n_actions)
        return (1.0 - self.epsilon) * policy_probs * (1.0 - policy_probs) / behaviour


@numba.njit(cache=True)
def _greedy_actions(preferences, uniforms):
    """Each row's argmax, its ties broken by its uniform u: the k-th maximiser, k =
    floor(u · the number of maximisers); each row's maximum and its number of
    maximisers. (Ψ is finite; a row whose first preference is NaN finds no maximiser and
    takes action 0.)"""
    n, n_actions = preferences.shape
    actions = np.zeros(n, dtype=np.int64)
    top = np.empty(n, dtype=np.float64)
    counts = np.empty(n, dtype=np.int64)
    for row in range(n):
        best, count = preferences[row, 0], 1
        for action in range(1, n_actions):
            if preferences[row, action] > best:
                best, count = preferences[row, action], 1
            elif preferences[row, action] == best:
                count += 1
        pick = np.int64(uniforms[row] * count)
        for action in range(n_actions):
            if preferences[row, action] == best:
                if pick == 0:
                    actions[row] = action
                    break
                pick -= 1
        top[row] = best
        counts[row] = count
    return actions, top, counts


class EpsilonGreedyFamily(DiscreteFamily):
    """ε-greedy over action values Q(s, ·) (the value-based learners).

    The greedy mass 1 - ε is split evenly among tied maximisers (a fresh Q = 0 ties every
    action, and a first-index tie-break would push one action only); every action gets
    ε/|A| more. The deterministic action is a maximiser, ties broken by the row's uniform
    (as for every discrete family).
    """

    def __init__(self, epsilon: float = 0.0):
        self.epsilon = float(epsilon)

    def distribution(self, preferences: np.ndarray) -> np.ndarray:
        best = preferences == preferences.max(axis=1, keepdims=True)
        greedy = best / best.sum(axis=1, keepdims=True)
        return (1.0 - self.epsilon) * greedy + self.epsilon / preferences.shape[1]


class GaussianFamily(DifferentiableFamily):
    """A Gaussian policy per action dimension around the potential (paper, section 2.3),
    with ε-greedy exploration uniform in the action box [low, high]:

        π(a|s) = Π_k N(a_k; Ψ_k(s), σ²),          β(a|s) = (1 - ε)·π(a|s) + ε/V,

    V the box's volume, a Gaussian sample clipped to the box. With ε = 1 the family is
    the uniform distribution over the box, which the authors' sampler used while Ψ had
    no tree.

    The density is the normalised Gaussian with the usual 2σ². The paper's formula (and
    the authors' code) has exp(-(a - Ψ)²/σ²) under a 1/√(2πσ²) that does not normalise
    it, while sampling a = Ψ + σ·N(0, 1); the usual form is the density of what is
    sampled, so the stored probabilities are true densities, and its gradient is half
    the paper's, a constant factor that the step size (and max-abs label scaling, which
    removes it) absorbs. Preferences and actions are ``(n, k)``; the derivatives are per
    dimension, ``(n, k)``:

        ∂π(a|s)/∂Ψ_k = π(a|s)·(a_k - Ψ_k(s))/σ²                      (Eq. 4)
        ∂ log β(a|s)/∂Ψ_k = (1 - ε)·π(a|s)/β(a|s)·(a_k - Ψ_k(s))/σ²,

    which is (a_k - Ψ_k(s))/σ² at ε = 0. The greedy action is the mean, clipped. The
    probabilities of a clipped sample are the densities at the clipped action, the
    action the env received.

    Draws: k standard normals per row and, when 0 < ε < 1, first one uniform per row for
    the exploration coin and k for the uniform action (ε = 1: only the k uniforms).
    """

    def __init__(self, width: float, low: np.ndarray, high: np.ndarray, epsilon: float = 0.0):
        self.width = float(width)
        self.low = np.asarray(low, dtype=np.float64)
        self.high = np.asarray(high, dtype=np.float64)
        self.epsilon = float(epsilon)
        self.log_volume = float(np.sum(np.log(self.high - self.low)))

    def sample(
        self, preferences: np.ndarray, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        n, k = preferences.shape
        if self.epsilon >= 1.0:
            actions = rng.uniform(self.low, self.high, size=(n, k))
            return actions, self.probabilities(preferences, actions)
        exploring = rng.random(n) < self.epsilon if self.epsilon > 0 else None
        uniform = rng.uniform(self.low, self.high, size=(n, k)) if self.epsilon > 0 else None
        noise = rng.standard_normal((n, k))
        actions = np.clip(preferences + self.width * noise, self.low, self.high)
        if exploring is not None:
            actions = np.where(exploring[:, None], uniform, actions)
        return actions, self.probabilities(preferences, actions)

    def probabilities(self, preferences: np.ndarray, actions: np.ndarray) -> np.ndarray:
        if self.epsilon == 0.0:
            return self.policy_probabilities(preferences, actions)
        uniform = np.exp(-self.log_volume)
        if self.epsilon >= 1.0:
            return np.full(len(actions), uniform)
        return (1.0 - self.epsilon) * self.policy_probabilities(
            preferences, actions
        ) + self.epsilon * uniform

    def policy_probabilities(self, preferences: np.ndarray, actions: np.ndarray) -> np.ndarray:
        return np.exp(self.log_policy_probabilities(preferences, actions))

    def log_policy_probabilities(
        self, preferences: np.ndarray, actions: np.ndarray
    ) -> np.ndarray:
        """log π(a_t|s_t), summed over the dimensions (finite where π underflows)."""
        z = (actions - preferences) / self.width
        log_density = -0.5 * z**2 - np.log(self.width * np.sqrt(2.0 * np.pi))
        return log_density.sum(axis=1)

    def log_behaviour(self, preferences: np.ndarray, actions: np.ndarray) -> np.ndarray:
        log_policy = self.log_policy_probabilities(preferences, actions)
        if self.epsilon == 0.0:
            return log_policy
        if self.epsilon >= 1.0:
            return np.full(len(actions), -self.log_volume)
        return np.logaddexp(
            np.log1p(-self.epsilon) + log_policy, np.log(self.epsilon) - self.log_volume
        )

    def gradient(self, preferences: np.ndarray, actions: np.ndarray) -> np.ndarray:
        density = self.policy_probabilities(preferences, actions)
        return density[:, None] * (actions - preferences) / self.width**2

    def log_gradient(self, preferences: np.ndarray, actions: np.ndarray) -> np.ndarray:
        score = (actions - preferences) / self.width**2
        if self.epsilon == 0.0:
            return score
        share = (1.0 - self.epsilon) * self.policy_probabilities(preferences, actions)
        return (share / self.probabilities(preferences, actions))[:, None] * score

    def greedy(
        self, preferences: np.ndarray, tie_uniforms: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The mean clipped to the box; a Gaussian's mode is never a tie."""
        return np.clip(preferences, self.low, self.high), np.zeros(len(preferences), bool)
