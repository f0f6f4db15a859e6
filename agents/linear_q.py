"""Linear action values over a Fourier basis, and the policy half of a learner over them.

Q(s, a) = w_a · φ(s): one weight vector per action over the basis features
(:mod:`agents.fourier`). Shared by Sarsa(λ) and LSPI, which differ only in how they
set the weights; both act ε-greedily over Q (:class:`agents.policies.EpsilonGreedyFamily`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from agents.fourier import FourierBasis


class LinearQ:
    """Q(s, a) = w_a · φ(s) with ``weights`` of shape ``(n_actions, n_features)``."""

    def __init__(self, basis: FourierBasis, n_actions: int):
        self.basis = basis
        self.n_actions = int(n_actions)
        self.weights = np.zeros((self.n_actions, basis.n_features))

    @classmethod
    def for_spaces(cls, observation_space: Any, action_space: Any, order: int) -> LinearQ:
        """Q over an env's spaces: the basis on the observation bounds (module docstring)."""
        if not isinstance(action_space, spaces.Discrete):
            raise ValueError(
                f"invalid env action space {action_space}: linear Q needs a Discrete action space"
            )
        if not isinstance(observation_space, spaces.Box):
            raise ValueError(
                f"invalid env observation space {observation_space}: the Fourier basis needs a Box"
            )
        basis = FourierBasis(observation_space.low, observation_space.high, order)
        return cls(basis, int(action_space.n))

    def values(self, states: np.ndarray) -> np.ndarray:
        """Q(s, ·) for a batch, shape ``(n, n_actions)``."""
        return self.basis.features(states) @ self.weights.T

    def state(self) -> dict[str, Any]:
        return {
            "low": self.basis.low.tolist(),
            "high": self.basis.high.tolist(),
            "order": self.basis.order,
            "weights": self.weights.tolist(),
        }

    @classmethod
    def from_state(cls, state: dict[str, Any]) -> LinearQ:
        weights = np.asarray(state["weights"], dtype=np.float64)
        q = cls(FourierBasis(state["low"], state["high"], int(state["order"])), len(weights))
        if weights.shape != q.weights.shape:
            raise ValueError(
                f"invalid linear Q state: weights of shape {weights.shape}, "
                f"expected {q.weights.shape}"
            )
        q.weights = weights
        return q


class LinearQPolicy:
    """The policy half of a learner holding a :class:`LinearQ` as ``q``: its preferences are
    Q(s, ·), read by the learner's ε-greedy family."""

    q: LinearQ | None

    def _preferences(self, states: np.ndarray) -> np.ndarray:
        return self._trained(self.q).values(states)
