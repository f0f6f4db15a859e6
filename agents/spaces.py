"""What a learner takes from an env: the spaces its representation covers, and
demonstrations that are episodes of the env.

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

from typing import Any

import numpy as np
from gymnasium import spaces

from agents.episodes import env_horizon
from pb_core.scoring import scoring_of
from pb_core.trajectory import Trajectory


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


def check_trajectories(demonstrations: Any) -> list[Trajectory]:
    """``demonstrations`` as a list: None (none) or a list or tuple of
    :class:`~pb_core.trajectory.Trajectory`; what they fit is checked against the env
    (:func:`check_demonstrations`)."""
    if demonstrations is None:
        return []
    if not isinstance(demonstrations, list | tuple):
        raise ValueError(
            f"invalid demonstrations of type {type(demonstrations).__name__}: expected a list "
            "of pb_core.trajectory.Trajectory"
        )
    for index, demonstration in enumerate(demonstrations):
        if not isinstance(demonstration, Trajectory):
            raise ValueError(
                f"invalid demonstrations[{index}] of type {type(demonstration).__name__}: "
                "expected a pb_core.trajectory.Trajectory"
            )
    return list(demonstrations)


def check_demonstrations(demonstrations: list[Trajectory], env: Any) -> None:
    """The one-line error unless every demonstration is an episode of ``env``'s kind:
    states of its observation shape, finite; actions of its action space; one reward
    and one stored probability per action; its horizon and its scoring (so that R(τ)
    compares with the sampled trajectories')."""
    observation_space, action_space = env.single_observation_space, env.single_action_space
    horizon, scoring = env_horizon(env), scoring_of(env)
    for index, demonstration in enumerate(demonstrations):
        where = f"invalid demonstrations[{index}]:"
        length = demonstration.length
        if length == 0:
            raise ValueError(f"{where} an episode of 0 steps: expected at least 1")
        states = np.asarray(demonstration.states)
        shape = (length, *observation_space.shape)
        if states.shape != shape:
            raise ValueError(
                f"{where} states of shape {states.shape}: expected {shape}, observations of "
                f"the env's {observation_space}"
            )
        _check_finite(where, "state", states)
        _check_actions(where, np.asarray(demonstration.actions), length, action_space)
        for name in ("rewards", "behaviour_probs"):
            values = np.asarray(getattr(demonstration, name))
            if values.shape != (length,):
                raise ValueError(
                    f"{where} {name} of shape {values.shape}: expected ({length},), one per "
                    "action"
                )
        _check_finite(where, "reward", demonstration.rewards)
        if demonstration.horizon != horizon:
            raise ValueError(
                f"{where} horizon {demonstration.horizon!r}: expected {horizon}, the env's"
            )
        if demonstration.scoring != scoring:
            raise ValueError(
                f"{where} scored by {demonstration.scoring}: expected the env's {scoring}"
            )


def _check_finite(where: str, name: str, values: np.ndarray) -> None:
    """Numbers, finite (integers are: a uint8 image is not copied into floats)."""
    values = np.asarray(values)
    if values.dtype.kind not in "biuf":
        raise ValueError(f"{where} {name}s of dtype {values.dtype}: expected numbers")
    if values.dtype.kind != "f":
        return
    finite = np.isfinite(values)
    if not finite.all():
        step = int(np.argwhere(~finite)[0][0])
        bad = values[~finite][0]
        raise ValueError(f"{where} {name} {bad} at step {step}: expected finite numbers")


def _check_actions(
    where: str, actions: np.ndarray, length: int, space: spaces.Space
) -> None:
    """Actions of a Discrete or a Box space (the learner has checked the space)."""
    shape = (length, *space.shape)
    if actions.shape != shape:
        raise ValueError(
            f"{where} actions of shape {actions.shape}: expected {shape}, actions of the "
            f"env's {space}"
        )
    integers = isinstance(space, spaces.Discrete)
    if actions.dtype.kind not in ("iu" if integers else "iuf"):
        raise ValueError(
            f"{where} actions of dtype {actions.dtype}: expected "
            f"{'integers' if integers else 'numbers'}, actions of the env's {space}"
        )
    if integers:
        outside = (actions < space.start) | (actions >= space.start + space.n)
    else:
        inside = np.isfinite(actions) & (actions >= space.low) & (actions <= space.high)
        outside = ~inside.reshape(length, -1).all(axis=1)
    if outside.any():
        step = int(np.flatnonzero(outside)[0])
        raise ValueError(
            f"{where} action {actions[step].tolist()} at step {step} is not in the env's {space}"
        )
