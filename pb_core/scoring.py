"""How an env's episodes are scored: every env of ``pb_envs`` declares it, the learners and
the bench read it.

An env declares its scoring as ``metadata["episode_scoring"]``, an
:class:`EpisodeScoring` (the single env's and the vector env's metadata carry the same
one). It answers the two questions that a termination alone cannot:

- **Was the goal reached?** ``goal`` says where that is read: ``"terminated"`` (every
  termination is reaching the goal: the classic domains, whose only termination is the
  goal), ``"info"`` (``info["goal_reached"]`` on the step that ends the episode, a bool,
  or a bool array in a vector env: Ms. Pac-Man, whose game over is a termination too),
  or ``"none"`` (no goal: the helicopter, whose crash is a termination).
- **What is the headline metric** (``protocol.md``)? ``metric`` is ``"steps_to_goal"``
  (the episode's steps, the horizon when the goal was not reached; lower is better),
  ``"score"`` (the undiscounted return, the game score; higher is better),
  ``"hovering_steps"`` (steps until the episode ended, capped at the horizon; higher is
  better) or ``"return"`` (the undiscounted return, for envs that declare nothing).

R(τ), the paper's T-step average reward that the tree learners optimise, follows the
metric: a ``steps_to_goal`` episode that reached the goal in n < H steps is scored as if
it stayed in the goal for the rest of the horizon, R(τ) = (Σ_t r_t + r_last·(H - n))/H
(``classic-domains.md``); every other episode scores R(τ) = Σ_t r_t / H.

An env that declares nothing is scored by :data:`RETURN`: no goal, the return as the
metric; that is what a Gymnasium env of another package gets.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from pb_core.checks import check_choice


@dataclass(frozen=True)
class EpisodeScoring:
    """The scoring of one env's episodes (see the module docstring)."""

    metric: str
    goal: str

    METRICS: ClassVar[tuple[str, ...]] = ("steps_to_goal", "score", "hovering_steps", "return")
    GOALS: ClassVar[tuple[str, ...]] = ("terminated", "info", "none")

    def __post_init__(self) -> None:
        check_choice("metric", self.metric, self.METRICS)
        check_choice("goal", self.goal, self.GOALS)
        if self.metric == "steps_to_goal" and self.goal == "none":
            raise ValueError("invalid scoring: metric 'steps_to_goal' needs a goal")

    @property
    def higher_is_better(self) -> bool:
        return self.metric != "steps_to_goal"

    def goal_reached(self, terminated: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        """Which rows of a vector step reached the goal (a bool array like ``terminated``)."""
        terminated = np.asarray(terminated, dtype=np.bool_)
        if self.goal == "terminated":
            return terminated.copy()
        if self.goal == "none":
            return np.zeros_like(terminated)
        if "goal_reached" not in info:
            raise ValueError(
                "invalid env info: the env's scoring reads info['goal_reached'], which it "
                "does not report"
            )
        return terminated & np.asarray(info["goal_reached"], dtype=np.bool_)

    def trajectory_reward(self, rewards: np.ndarray, goal_reached: bool, horizon: int) -> float:
        """R(τ) of one episode (module docstring)."""
        total = float(np.sum(rewards))
        if self.metric == "steps_to_goal" and goal_reached:
            total += float(rewards[-1]) * (horizon - len(rewards))
        return total / horizon

    def headline(self, length: int, total_return: float, goal_reached: bool, horizon: int) -> float:
        """The episode's headline metric (module docstring)."""
        if self.metric == "steps_to_goal":
            return float(length if goal_reached else horizon)
        if self.metric == "hovering_steps":
            return float(min(length, horizon))
        return float(total_return)


STEPS_TO_GOAL = EpisodeScoring("steps_to_goal", "terminated")
"""The classic domains: goal tasks, scored in steps to the goal."""

GAME_SCORE = EpisodeScoring("score", "info")
"""Ms. Pac-Man: the game score; clearing the level is the goal (``info["goal_reached"]``)."""

HOVERING_STEPS = EpisodeScoring("hovering_steps", "none")
"""The helicopter: hovering steps until a crash; no goal."""

RETURN = EpisodeScoring("return", "none")
"""An env that declares no scoring: its return, no goal."""


def scoring_of(env: Any) -> EpisodeScoring:
    """The scoring an env (single or vector, wrapped or not) declares, :data:`RETURN` if none."""
    scoring = (getattr(env, "metadata", None) or {}).get("episode_scoring", RETURN)
    if not isinstance(scoring, EpisodeScoring):
        raise ValueError(
            f"invalid env metadata['episode_scoring'] {scoring!r}: expected a "
            "pb_core.scoring.EpisodeScoring"
        )
    return scoring
