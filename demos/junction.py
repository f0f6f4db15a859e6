"""Steps of a replay: every tick as it was played, or a tick-by-tick Ms. Pac-Man recording
cut into ``decision="junction"`` steps.

A junction-mode env (:mod:`pb_envs.pacman.play`) asks for a move only at decision
points: the start, and after every tick that :func:`~pb_envs.pacman.play.ends_junction_step`
marks (she reached a junction, stands still, lost a life, or the episode ended); between
them she follows the corridor. :class:`JunctionSteps` cuts a tick-by-tick replay at the
same points, so a recording made by a person (who plays ticks) serves a learner that
decides at junctions:

- the state of a step is the observation at its decision point;
- its action is the move taken when leaving the decision point, the direction she
  actually moved in on its first tick (0..3; 4 if she stood still), which a junction env
  would also execute when asked for it there; its probability is the one recorded
  with that tick's action;
- its reward is the sum of the rewards of its ticks, up to the next decision point.

A person may turn back in a corridor between two decision points, which a junction env
cannot do: such a step still summarises the ticks to the next decision point, with the
move that left the first one. When every corridor was followed, running a junction env
from the same seed with these actions replays the same game (tested).
"""

from __future__ import annotations

import numpy as np

from pb_envs.pacman.play import ends_junction_step
from pb_envs.pacman.state import GameState


class TickSteps:
    """Every tick is a step: the recorded actions, probabilities and rewards as they are."""

    def __init__(self) -> None:
        self.states: list[np.ndarray] = []
        self.actions: list[int] = []
        self.probabilities: list[float] = []
        self.rewards: list[float] = []

    def before_tick(self, observation: np.ndarray, action: int, probability: float) -> None:
        self.states.append(observation)
        self.actions.append(action)
        self.probabilities.append(probability)

    def after_tick(self, game: GameState | None, reward: float, life_lost: bool) -> None:
        self.rewards.append(reward)

    def finish(self) -> None:
        """The episode ended (nothing left open in tick steps)."""


class JunctionSteps(TickSteps):
    """The steps of a ``decision="junction"`` learner (module docstring)."""

    def __init__(self) -> None:
        super().__init__()
        self._at_decision = True
        self._leaving = False
        self._segment_reward = 0.0

    def before_tick(self, observation: np.ndarray, action: int, probability: float) -> None:
        self._leaving = self._at_decision
        if self._leaving:
            self.states.append(observation)
            self.probabilities.append(probability)
            self._segment_reward = 0.0

    def after_tick(self, game: GameState | None, reward: float, life_lost: bool) -> None:
        if self._leaving:
            self.actions.append(int(game.pacman_dir[0]))
        self._segment_reward += reward
        self._at_decision = bool(ends_junction_step(game, np.array([life_lost]))[0])
        if self._at_decision:
            self.rewards.append(self._segment_reward)

    def finish(self) -> None:
        if not self._at_decision:
            # Ended between decision points (only by a time limit): close the last step.
            self.rewards.append(self._segment_reward)
            self._at_decision = True
