"""The one lockstep episode runner: n episodes of a policy on the rows of a vector env.

Algorithm 1 line 4 samples m trajectories with the current policy; the bench's rollouts
and evaluations run n episodes of a controller or a learner. Both are
:func:`run_episodes`: the rows of one vector env are stepped together, the policy is
called once per time step on the rows whose episode is running, and every step is
recorded into :class:`~pb_core.trajectory.Trajectory` objects.

Scheduling. Row i runs episodes i, i + K, i + 2K, ... (K = ``num_envs``), so the sample
is not biased towards short episodes, which would finish first. The trajectories come
back in episode order.

Finished rows. A vector env in Gymnasium's DISABLED autoreset mode (what
:func:`make_vector_env` builds for ``pb_envs``'s ids; their native envs then freeze a
finished row: no simulation, no new observation, no random draw) has a finished row
restarted by ``reset(options={"reset_mask": ...})`` when it has another episode to run,
and left frozen otherwise. A NEXT_STEP env (what :func:`make_vector_env` builds for
other ids, or a user's vector env) resets a finished row on the next step by itself:
that step is not part of any episode.

Scoring. Every trajectory records ``terminated``, ``truncated`` and ``goal_reached``
separately; whether a termination reached the goal is the env's declared
:class:`~pb_core.scoring.EpisodeScoring`.
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode

from pb_core.checks import check_positive_int
from pb_core.scoring import scoring_of
from pb_core.trajectory import Trajectory

Decide = Callable[
    [np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray | None, np.ndarray | None]
]
"""(observations of the running rows ``(n, ...)``, their row indices) → (actions, stored
probabilities or None, preferences or None). None probabilities are stored as 1, a
deterministic choice. A policy of the observations alone ignores the indices; a
controller that reads the env's state (Ms. Pac-Man's) needs them."""


def make_vector_env(
    env: str | gym.vector.VectorEnv, num_envs: int, **env_kwargs: Any
) -> gym.vector.VectorEnv:
    """The env a learner or the bench runs on: a registered id becomes a vector env of
    ``num_envs`` rows, its envs built with the constructor keywords ``env_kwargs`` (e.g.
    Ms. Pac-Man's ``decision="junction"``). The one vector-env factory of the project:
    the bench's training and evaluation envs (:mod:`pb_bench.running.envs`) are built here too.

    ``"module:id"`` (Gymnasium's form, e.g. ``"pb_envs:CorridorWorld-PB-v0"``) imports the
    module first, which registers its ids.

    An id whose native vector env (``vector_entry_point``) takes the ``autoreset_mode``
    keyword, as every ``pb_envs`` env does, gets it in DISABLED mode. Any other id (such
    as Gymnasium's CartPole-v1, whose native vector env takes no such keyword) gets
    Gymnasium's ``SyncVectorEnv`` of its single env in NEXT_STEP mode: Gymnasium's
    DISABLED ``SyncVectorEnv`` refuses a step of a finished row, and a lockstep run keeps
    stepping the rows whose episodes are over (module docstring). A ``VectorEnv`` is used
    as it is, and takes no keywords.
    """
    if isinstance(env, gym.vector.VectorEnv):
        if env_kwargs:
            raise ValueError(
                f"invalid env keywords {sorted(env_kwargs)} for an already built vector env "
                f"{env}: expected an env id to build with them"
            )
        return env
    if not isinstance(env, str):
        raise ValueError(f"invalid env {env!r}: expected an env id or a gymnasium VectorEnv")
    num_envs = check_positive_int("num_envs", num_envs)
    if ":" in env:
        # Gymnasium's "module:id" form: importing the module registers the id.
        module, env = env.split(":", 1)
        importlib.import_module(module)
    if env not in gym.registry:
        known = ", ".join(sorted(i for i in gym.registry if "-PB-" in i)) or "none"
        raise ValueError(
            f"unknown env id {env!r}: expected a registered id (import pb_envs first, or "
            f"pass 'pb_envs:{env}'); PolicyBoost Bench ids registered: {known}"
        )
    if _native_takes_autoreset_mode(gym.spec(env)):
        return gym.make_vec(
            env, num_envs=num_envs, vectorization_mode="vector_entry_point",
            autoreset_mode=AutoresetMode.DISABLED, **env_kwargs,
        )
    return gym.make_vec(
        env, num_envs=num_envs, vectorization_mode="sync",
        vector_kwargs={"autoreset_mode": AutoresetMode.NEXT_STEP}, **env_kwargs,
    )


def _native_takes_autoreset_mode(spec: gym.envs.registration.EnvSpec) -> bool:
    """Whether the id has a native vector env whose constructor takes ``autoreset_mode``."""
    creator = spec.vector_entry_point
    if creator is None:
        return False
    if isinstance(creator, str):
        creator = gym.envs.registration.load_env_creator(creator)
    return "autoreset_mode" in inspect.signature(creator).parameters


def env_horizon(env: gym.vector.VectorEnv) -> int:
    """The episode horizon H of a vector env (its ``max_episode_steps``)."""
    horizon = getattr(env.unwrapped, "max_episode_steps", None)
    if horizon is None and env.spec is not None:
        horizon = env.spec.max_episode_steps
    if horizon is None:
        raise ValueError(f"the env {env} has no max_episode_steps: a horizon is needed for R(τ)")
    return int(horizon)


def _ignored_actions(space: spaces.Space, num_envs: int) -> np.ndarray:
    """A batch of valid actions for the rows whose action the env ignores."""
    if isinstance(space, spaces.Discrete):
        return np.full(num_envs, space.start, dtype=np.int64)
    if isinstance(space, spaces.Box):
        return np.repeat(np.clip(0.0, space.low, space.high)[None], num_envs, axis=0).astype(
            space.dtype
        )
    raise ValueError(f"invalid env action space {space}: expected a Discrete or a Box")


def run_episodes(
    env: gym.vector.VectorEnv, decide: Decide, n_episodes: int, seed: int | None = None
) -> list[Trajectory]:
    """Run exactly ``n_episodes`` episodes of ``decide`` (module docstring), in episode order.

    ``seed`` seeds the env's first reset (None continues its generator).
    """
    n_episodes = check_positive_int("n_episodes", n_episodes)
    mode = env.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
    if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.DISABLED):
        raise ValueError(f"invalid env autoreset mode {mode}: expected NEXT_STEP or DISABLED")
    disabled = mode == AutoresetMode.DISABLED
    horizon, scoring, rows = env_horizon(env), scoring_of(env), env.num_envs

    quota = np.array([len(range(row, n_episodes, rows)) for row in range(rows)])
    episode = np.where(quota > 0, np.arange(rows), -1)  # the episode each row runs
    started = (quota > 0).astype(np.int64)
    live = quota > 0
    resetting = np.zeros(rows, dtype=np.bool_)  # NEXT_STEP: the env resets them this step
    ignored = _ignored_actions(env.single_action_space, rows)
    step_actions = ignored.copy()
    ends = np.zeros((n_episodes, 3), dtype=np.bool_)  # terminated, truncated, goal reached
    records: list[tuple[np.ndarray, ...]] = []

    observations, _ = env.reset(seed=seed)
    while live.any() or resetting.any():
        index = np.flatnonzero(live)
        if len(index):
            states = observations[index]
            actions, probabilities, preferences = decide(states, index)
            # Rows not running get the same valid action every step (a NEXT_STEP env
            # keeps stepping them, so what they do must not depend on their past).
            step_actions[:] = ignored
            step_actions[index] = actions
        observations, rewards, terminated, truncated, info = env.step(step_actions)
        if len(index):
            if probabilities is None:
                probabilities = np.ones(len(index))
            records.append(
                (episode[index], states, np.asarray(actions), probabilities,
                 rewards[index], preferences)
            )
        if resetting.any():
            # NEXT_STEP: this step reset them; their episode starts from its observation.
            live |= resetting
            resetting[:] = False
        ended = index[terminated[index] | truncated[index]]
        if not len(ended):
            continue
        goal = scoring.goal_reached(terminated, info)
        ends[episode[ended]] = np.column_stack((terminated[ended], truncated[ended], goal[ended]))
        again = ended[started[ended] < quota[ended]]
        live[ended] = False
        if len(again):
            episode[again] = again + rows * started[again]
            started[again] += 1
            if disabled:
                mask = np.zeros(rows, dtype=np.bool_)
                mask[again] = True
                observations, _ = env.reset(options={"reset_mask": mask})
                live[again] = True
            else:
                resetting[again] = True
    return _trajectories(records, ends, n_episodes, horizon, scoring)


def _trajectories(records, ends, n_episodes, horizon, scoring) -> list[Trajectory]:
    """Regroup the per-time-step records of the running rows into one trajectory per episode."""
    episode_ids = np.concatenate([r[0] for r in records])
    order = np.argsort(episode_ids, kind="stable")
    bounds = np.searchsorted(episode_ids[order], np.arange(n_episodes + 1))

    def per_episode(column: int) -> list[np.ndarray] | None:
        if records[0][column] is None:
            return None
        flat = np.concatenate([r[column] for r in records])[order]
        return [flat[bounds[e] : bounds[e + 1]] for e in range(n_episodes)]

    states, actions, probabilities, rewards, preferences = (per_episode(c) for c in range(1, 6))
    return [
        Trajectory(
            states=states[e],
            actions=actions[e],
            behaviour_probs=probabilities[e],
            rewards=rewards[e],
            terminated=bool(ends[e, 0]),
            truncated=bool(ends[e, 1]),
            goal_reached=bool(ends[e, 2]),
            horizon=horizon,
            scoring=scoring,
            preferences=None if preferences is None else preferences[e],
        )
        for e in range(n_episodes)
    ]
