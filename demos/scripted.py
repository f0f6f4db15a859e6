"""An episode played by a program instead of a person, as an :class:`~demos.format.Episode`
ready to :func:`~demos.format.save` (the shipped demonstrations are made with it).

``choose(observation, info, env) -> (action, probability)`` is called before every
step with the current observation, the info of the reset or of the last step, and the
env (``env.unwrapped`` holds Ms. Pac-Man's game, which the reference controllers read);
``probability`` is the chance with which the program chose the action, or None for a
deterministic choice (an episode of only such choices stores no probabilities).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from demos.format import Episode, constructor_kwargs
from pb_core.checks import check_seed
from pb_core.scoring import scoring_of

Choose = Callable[[np.ndarray, dict[str, Any], gym.Env], tuple[int, float | None]]


def scripted_episode(
    env_id: str,
    choose: Choose,
    seed: int,
    source: str,
    env_kwargs: dict[str, Any] | None = None,
    details: dict[str, Any] | None = None,
) -> Episode:
    """One whole episode of ``choose`` on ``gymnasium.make(env_id, **env_kwargs)`` (all
    constructor keywords pinned) from ``reset(seed=seed)``."""
    kwargs = constructor_kwargs(env_id, env_kwargs)
    env = gym.make(env_id, disable_env_checker=True, **kwargs)
    try:
        observation, info = env.reset(seed=check_seed(seed))
        actions, probabilities, rewards = [], [], []
        terminated = truncated = False
        while not (terminated or truncated):
            action, probability = choose(observation, info, env)
            actions.append(int(action))
            probabilities.append(probability)
            observation, reward, terminated, truncated, info = env.step(int(action))
            rewards.append(float(reward))
        scoring = scoring_of(env.unwrapped)
        goal = bool(scoring.goal_reached(np.array([terminated]), info)[0])
        horizon = int(env.spec.max_episode_steps)
    finally:
        env.close()
    stored = None if all(p is None for p in probabilities) else np.array(
        [1.0 if p is None else p for p in probabilities], dtype=np.float64
    )
    return Episode(
        env_id=env_id,
        env_kwargs=kwargs,
        seed=int(seed),
        source=source,
        actions=np.array(actions, dtype=np.int64),
        rewards=np.array(rewards, dtype=np.float64),
        probabilities=stored,
        score=scoring.headline(len(actions), float(np.sum(rewards)), goal, horizon),
        terminated=bool(terminated),
        truncated=bool(truncated),
        goal_reached=goal,
        details=dict(details or {}),
    )
