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
from agents.learner_file import Fields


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
        """Q(s, ·) for a batch, shape ``(n, n_actions)``: the preferences of the ε-greedy
        family."""
        return self.basis.features(states) @ self.weights.T

    def state(self) -> dict[str, Any]:
        return {
            "low": self.basis.low.tolist(),
            "high": self.basis.high.tolist(),
            "order": self.basis.order,
            "weights": self.weights.tolist(),
        }

    @classmethod
    def from_fields(
        cls, q: Fields, order: int | None, observation_shape: tuple[int, ...]
    ) -> LinearQ:
        """The inverse of :meth:`state`, from a file's ``q`` (its every field checked): the
        basis of ``order`` (a learner file's ``params.order``; None: the order saved, as a
        policy file has no other) over the bounds of a one-dimensional observation, and a
        row of weights per action."""
        q.only(("low", "high", "order", "weights"))
        shape = list(observation_shape)
        if len(shape) != 1:
            raise q.error(
                f"observation_shape {shape}: expected one dimension, the vector a Fourier "
                "basis is over"
            )
        bounds = f"per value of observation_shape {shape}"
        low = q.array("low", tuple(shape), f"the basis's lower bound {bounds}")
        high = q.array("high", tuple(shape), f"the basis's upper bound {bounds}")
        if not (high > low).all():
            raise q.fail("high", f"{high.tolist()}: expected above {q.name}.low {low.tolist()}")
        saved_order = q.integer("order", 0)
        if order is not None and saved_order != order:
            raise q.fail("order", f"{saved_order}: expected {order}, params.order")
        basis = q.checked("order", lambda: FourierBasis(low, high, saved_order))
        weights = q.array(
            "weights", ("n_actions", basis.n_features),
            f"a row per action of the {basis.n_features} basis features",
        )
        linear_q = cls(basis, len(weights))
        linear_q.weights = weights
        return linear_q


class LinearQPolicy:
    """The policy half of a learner holding a :class:`LinearQ` as ``q``: its preferences are
    Q(s, ·), read by the learner's ε-greedy family."""

    q: LinearQ | None

    def _preference_model(self) -> LinearQ:
        return self._trained(self.q)
