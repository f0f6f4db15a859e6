"""One recorded episode, :class:`Trajectory`: what the learners learn from and what a
demonstration becomes, whoever produced it (a sampler, a person, a controller).

It lives in ``pb_core`` so that ``agents`` (which learns from trajectories) and ``demos``
(which records and replays them) share it without importing each other.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pb_core.scoring import STEPS_TO_GOAL, EpisodeScoring


@dataclass(frozen=True, eq=False)
class Trajectory:
    """One episode of ``length`` steps.

    - ``states[t]``, ``actions[t]``, ``rewards[t]``: step t (the state it was taken in, the
      action, the reward it earned). Discrete actions are int64 ``(length,)``, continuous
      ones float64 ``(length, k)``.
    - ``behaviour_probs[t]``: the probability (a density for continuous actions) stored
      with step t: by default that with which ``actions[t]`` was chosen, exploration
      included; a policy family may document another (1 for a person's choice).
    - ``terminated`` / ``truncated``: how the episode ended, as the env said; both False
      for an episode cut short by its recorder. ``goal_reached``: whether it reached the
      goal, by the env's :class:`~pb_core.scoring.EpisodeScoring` (a termination need
      not be a goal: Ms. Pac-Man's game over, the helicopter's crash).
    - ``horizon``: the env's H (``max_episode_steps``); ``scoring``: how it is scored.
    - ``preferences`` (optional): the sampling policy's Ψ at every step, shape
      ``(length, n_actions)`` (or ``(length, k)``), so a learner need not recompute it.
    """

    states: np.ndarray
    actions: np.ndarray
    behaviour_probs: np.ndarray
    rewards: np.ndarray
    terminated: bool
    truncated: bool
    goal_reached: bool
    horizon: int
    scoring: EpisodeScoring = STEPS_TO_GOAL
    preferences: np.ndarray | None = None

    @property
    def length(self) -> int:
        return len(self.actions)

    @property
    def total_return(self) -> float:
        return float(self.rewards.sum())

    @property
    def trajectory_reward(self) -> float:
        """R(τ), the paper's T-step average reward (:mod:`pb_core.scoring`)."""
        return self.scoring.trajectory_reward(self.rewards, self.goal_reached, self.horizon)

    @property
    def headline(self) -> float:
        """The episode's headline metric (``protocol.md``, :mod:`pb_core.scoring`)."""
        return self.scoring.headline(
            self.length, self.total_return, self.goal_reached, self.horizon
        )
