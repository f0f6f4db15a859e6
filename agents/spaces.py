"""What a learner takes from an env: the spaces its representation covers.

Every learner reads observations as a ``Box`` (an array of numbers, any shape: the tree
learners and the linear Gaussian REINFORCE flatten it); a grid (tabular REINFORCE) or a
Fourier basis (Sarsa(λ), LSPI) is over a vector of state variables within finite
bounds, so those need a one-dimensional ``Box`` with finite bounds. Actions are
``Discrete(n)`` from 0, or a bounded one-dimensional ``Box`` for a Gaussian family
(:func:`agents.policies.is_bounded_vector_box`). A learner checks the env's spaces when
``learn`` starts, before anything is built or sampled: a space that does not fit is one
line naming it and what the learner expected (:meth:`agents.base.Learner._check_env`).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces


def check_box_observations(
    space: spaces.Space, learner: str, vector_of: str | None = None
) -> None:
    """The one-line error unless ``space`` is a ``Box`` of numbers; with ``vector_of``
    (what the learner spans over it, e.g. "its grid"), a one-dimensional ``Box`` with
    finite bounds, high > low."""
    where = f"invalid env observation space {space} for {learner}: expected"
    if not isinstance(space, spaces.Box) or space.dtype.kind not in "iuf":
        raise ValueError(f"{where} a Box (an array of numbers)")
    if vector_of is None:
        return
    if len(space.shape) != 1:
        raise ValueError(
            f"{where} a one-dimensional Box ({vector_of} is over a vector of state variables)"
        )
    low, high = space.low.astype(np.float64), space.high.astype(np.float64)
    if not (np.isfinite(low).all() and np.isfinite(high).all() and (high > low).all()):
        raise ValueError(f"{where} finite bounds, high > low ({vector_of} spans them)")


def is_discrete_from_zero(space: spaces.Space) -> bool:
    """Whether ``space`` is ``Discrete(n)`` with actions 0..n-1, what a learner indexes."""
    return isinstance(space, spaces.Discrete) and int(space.start) == 0
