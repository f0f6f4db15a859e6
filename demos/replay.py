"""Replaying a recorded episode: the check that a file tells the truth, and the
demonstration a learner gets from it.

:func:`replay` re-runs the episode's env (``gymnasium.make(env_id, **env_kwargs)``,
with its registered time limit) from the recorded reset seed with the recorded
actions, and requires every reward, the end of the episode (on the last action, not
before or after), its flags and its score to be exactly the recorded ones. The
observations are not stored: the replay regenerates them, in the observation mode
asked for (Ms. Pac-Man's ``obs_type``, ``features`` or ``grid``), and a tick-by-tick
Ms. Pac-Man recording can be cut into ``decision="junction"`` steps
(:mod:`demos.junction`), so one recording serves every configuration.

The result is a :class:`pb_core.trajectory.Trajectory`, the type every learner of
``agents`` learns from (PolicyBoost's ``demonstrations`` take a list of them):

- ``states``: the regenerated observations, ``(length, *observation shape)`` in the
  observation space's dtype (float32 features, uint8 grid, float64 classic states);
- ``actions``: int64 ``(length,)`` (junction steps: the moves that left the decision
  points);
- ``behaviour_probs``: float64 ``(length,)``, the recorded probabilities, 1 where the
  file has none (a person's choices);
- ``rewards``: float64 ``(length,)`` (junction steps: summed over their ticks);
- ``terminated``, ``truncated``, ``goal_reached``: as the replay ended (and as recorded);
- ``horizon``: the env's registered ``max_episode_steps`` (what the learners' vector envs
  use for R(τ)); ``scoring``: the env's ``metadata["episode_scoring"]``;
  ``preferences``: None.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from demos.format import DemoFileError, Episode, constructor_kwargs, read
from demos.junction import JunctionSteps, TickSteps
from pb_core.checks import check_choice, is_int
from pb_core.scoring import scoring_of
from pb_core.trajectory import Trajectory
from pb_envs.pacman.play import DECISIONS


def replay_env_kwargs(
    episode: Episode, obs_type: str | None, decision: str | None
) -> tuple[dict[str, Any], bool]:
    """The env keywords of a replay and whether to cut it into junction steps.

    ``obs_type`` / ``decision`` None keep the recording's; an env without such a keyword
    (the classic domains) takes None only.
    """
    kwargs = dict(episode.env_kwargs)
    known = constructor_kwargs(episode.env_id)
    if obs_type is not None:
        if "obs_type" not in known:
            raise ValueError(
                f"invalid obs_type {obs_type!r}: {episode.env_id} has one observation mode "
                "(expected None)"
            )
        kwargs["obs_type"] = obs_type
    to_junction = False
    if decision is not None:
        if "decision" not in known:
            raise ValueError(
                f"invalid decision {decision!r}: {episode.env_id} decides every step "
                "(expected None)"
            )
        check_choice("decision", decision, DECISIONS)
        recorded = kwargs.get("decision", known["decision"])
        if recorded == "junction" and decision == "tick":
            raise ValueError(
                "invalid decision 'tick': the episode was recorded at junctions, which "
                "cannot be expanded into ticks (expected 'junction' or None)"
            )
        to_junction = recorded == "tick" and decision == "junction"
    return kwargs, to_junction


def replay(
    episode: Episode,
    obs_type: str | None = None,
    decision: str | None = None,
    where: str = "demo episode",
    index: int = 0,
) -> Trajectory:
    """The verified demonstration of one episode (module docstring).

    A replay that departs from the recording is a :class:`DemoFileError` naming
    ``where`` (the file), the episode ``index`` and the field that disagrees.
    """
    kwargs, to_junction = replay_env_kwargs(episode, obs_type, decision)

    def mismatch(field_name: str, problem: str) -> DemoFileError:
        return DemoFileError(where, index, field_name, f"{problem} (the replay from seed "
                             f"{episode.seed} departs from the recording)")

    env = gym.make(episode.env_id, disable_env_checker=True, **kwargs)
    try:
        steps = JunctionSteps() if to_junction else TickSteps()
        has_game = hasattr(env.unwrapped, "game")  # Ms. Pac-Man: junction steps read it
        probabilities = (
            episode.probabilities if episode.probabilities is not None
            else np.ones(episode.length)
        )
        observation, info = env.reset(seed=episode.seed)
        terminated = truncated = False
        for step, action in enumerate(episode.actions.tolist()):
            if terminated or truncated:
                raise mismatch(
                    "actions", f"the episode ended after step {step - 1}, but the file has "
                    f"{episode.length} actions"
                )
            steps.before_tick(observation, action, float(probabilities[step]))
            observation, reward, terminated, truncated, info = env.step(action)
            if reward != episode.rewards[step]:
                raise mismatch(
                    "rewards", f"the reward of step {step} is {reward!r}, the file says "
                    f"{float(episode.rewards[step])!r}"
                )
            game = env.unwrapped.game if has_game else None
            steps.after_tick(game, float(reward), bool(info.get("life_lost", False)))
        if not (terminated or truncated):
            raise mismatch(
                "length", f"the episode is still running after the file's {episode.length} "
                "steps"
            )
        steps.finish()
        scoring = scoring_of(env.unwrapped)
        goal = bool(scoring.goal_reached(np.array([terminated]), info)[0])
        horizon = int(env.spec.max_episode_steps)
        total = float(np.sum(episode.rewards))
        score = scoring.headline(episode.length, total, goal, horizon)
        if "score" in info and info["score"] != score:
            raise mismatch("score", f"the game's score {info['score']} is not the rewards' sum")
        for name, replayed, recorded in (
            ("terminated", terminated, episode.terminated),
            ("truncated", truncated, episode.truncated),
            ("goal_reached", goal, episode.goal_reached),
            ("score", score, episode.score),
        ):
            if replayed != recorded:
                raise mismatch(
                    name, f"the replay ends with {replayed!r}, the file says {recorded!r}"
                )
    finally:
        env.close()
    return Trajectory(
        states=np.stack(steps.states),
        actions=np.array(steps.actions, dtype=np.int64),
        behaviour_probs=np.array(steps.probabilities, dtype=np.float64),
        rewards=np.array(steps.rewards, dtype=np.float64),
        terminated=bool(terminated),
        truncated=bool(truncated),
        goal_reached=goal,
        horizon=horizon,
        scoring=scoring,
    )


def load(
    path: str | os.PathLike,
    obs_type: str | None = None,
    decision: str | None = None,
    episodes: Sequence[int] | None = None,
) -> list[Trajectory]:
    """The demonstrations of a file: :func:`demos.format.read` validates it, then every
    episode (or those of ``episodes``, indices into the file) is replayed and checked
    (:func:`replay`). ``obs_type`` (``"features"`` or ``"grid"``) and ``decision``
    (``"tick"`` or ``"junction"``) choose the Ms. Pac-Man configuration of the
    trajectories; None keeps the recording's. The first problem is one
    :class:`~demos.format.DemoFileError` and nothing is returned.
    """
    records = read(path)
    if episodes is None:
        chosen = list(range(len(records)))
    else:
        chosen = list(episodes)
        bad = [k for k in chosen if not is_int(k) or not 0 <= k < len(records)]
        if bad or not chosen:
            raise ValueError(
                f"invalid episodes {episodes!r}: expected a non-empty list of indices in "
                f"0..{len(records) - 1}"
            )
    where = f"demo file '{path}'"
    return [
        replay(records[k], obs_type, decision, where=where, index=int(k)) for k in chosen
    ]
