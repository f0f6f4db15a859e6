"""Trajectories, and sampling m of them in lockstep on a native vector env.

Algorithm 1 line 4 samples m trajectories with the current policy. Here the m
episodes run in the rows of one vector env, stepped together: the policy is
evaluated for all live rows in one call per time step, and a row is no longer used
once its episode has ended (its later, auto-reset steps are ignored).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import gymnasium as gym
import numpy as np


@dataclass(frozen=True, eq=False)
class Trajectory:
    """One episode: what the learners need of it.

    ``behaviour_probs[t]`` is the probability with which ``actions[t]`` was drawn
    (exploration included). ``preferences`` (optional) holds the sampling policy's
    action preferences at every step, shape ``(length, n_actions)`` (Ψ(s_t, ·) for a
    Gibbs policy), so that a learner need not evaluate them again.
    """

    states: np.ndarray
    actions: np.ndarray
    behaviour_probs: np.ndarray
    rewards: np.ndarray
    reached_goal: bool
    horizon: int
    preferences: np.ndarray | None = None

    @property
    def length(self) -> int:
        return len(self.actions)

    @property
    def total_return(self) -> float:
        return float(self.rewards.sum())

    @property
    def trajectory_reward(self) -> float:
        """R(τ), the paper's T-step average reward, as the authors' code scores it.

        A goal-reaching trajectory of n < H steps counts as if it stayed in the goal
        for the rest of the horizon H: R(τ) = (Σ_t r_t + r_last·(H - n)) / H; one that
        never reached the goal scores Σ_t r_t / H (spec: classic-domains.md). Reaching
        the goal sooner scores higher, and every unfinished trajectory of the classic
        domains scores -1.
        """
        held = self.rewards[-1] * (self.horizon - self.length) if self.reached_goal else 0.0
        return float((self.rewards.sum() + held) / self.horizon)


def make_vector_env(env: str | gym.vector.VectorEnv, num_envs: int) -> gym.vector.VectorEnv:
    """The env a learner samples from: a registered id becomes its native vector env."""
    if isinstance(env, gym.vector.VectorEnv):
        return env
    if not isinstance(env, str):
        raise TypeError(f"invalid env {env!r}: expected an env id or a gymnasium VectorEnv")
    if env not in gym.registry:
        known = ", ".join(sorted(i for i in gym.registry if "-PB-" in i)) or "none"
        raise ValueError(
            f"unknown env id {env!r}: expected a registered id (import pb_envs first); "
            f"PolicyBoost Bench ids registered: {known}"
        )
    return gym.make_vec(env, num_envs=num_envs, vectorization_mode="vector_entry_point")


def env_horizon(env: gym.vector.VectorEnv) -> int:
    """The episode horizon H of a vector env (its ``max_episode_steps``)."""
    horizon = getattr(env.unwrapped, "max_episode_steps", None)
    if horizon is None and env.spec is not None:
        horizon = env.spec.max_episode_steps
    if horizon is None:
        raise ValueError(f"the env {env} has no max_episode_steps: a horizon is needed for R(τ)")
    return int(horizon)


PolicyFunction = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
"""Maps live states (n, d) to (behaviour probabilities, preferences), each (n, A)."""


def sample_trajectories(
    env: gym.vector.VectorEnv,
    policy: PolicyFunction,
    m: int,
    rng: np.random.Generator,
    seed: int | None = None,
) -> list[Trajectory]:
    """Sample ``m`` trajectories, ``env.num_envs`` at a time, in lockstep.

    Each batch starts with ``env.reset(seed=seed)`` (the seed only for the first
    batch: an env reseeded every batch would replay the same starts), runs until every
    row's episode has ended, and draws the actions from the behaviour probabilities
    with ``rng``. NEXT_STEP autoreset is assumed, as every ``pb_envs`` env has.
    """
    horizon = env_horizon(env)
    trajectories: list[Trajectory] = []
    while len(trajectories) < m:
        rows = min(env.num_envs, m - len(trajectories))
        observations, _ = env.reset(seed=seed if not trajectories else None)
        seed = None
        states, actions, chosen, rewards, policies = [], [], [], [], []
        live = np.zeros(env.num_envs, dtype=np.bool_)
        live[:rows] = True
        reached = np.zeros(env.num_envs, dtype=np.bool_)
        lengths = np.zeros(env.num_envs, dtype=np.int64)
        step_actions = np.zeros(env.num_envs, dtype=np.int64)
        while live.any():
            index = np.flatnonzero(live)
            live_states = observations[index]
            behaviour, preferences = policy(live_states)
            # Inverse-CDF draw, one uniform per live row.
            cumulative = np.cumsum(behaviour, axis=1)
            u = rng.random(len(index))[:, None] * cumulative[:, -1:]
            drawn = np.minimum((u >= cumulative).sum(axis=1), behaviour.shape[1] - 1)
            step_actions[:] = 0
            step_actions[index] = drawn
            observations, step_rewards, terminated, truncated, _ = env.step(step_actions)
            states.append((index, live_states))
            actions.append(drawn)
            chosen.append(behaviour[np.arange(len(index)), drawn])
            rewards.append(step_rewards[index])
            policies.append(preferences)
            lengths[index] += 1
            reached[index] |= terminated[index]
            live[index] = ~(terminated[index] | truncated[index])
        trajectories.extend(
            _split_rows(states, actions, chosen, rewards, policies, rows, reached, horizon)
        )
    return trajectories


def _split_rows(states, actions, chosen, rewards, policies, rows, reached, horizon):
    """Regroup the per-time-step records (live rows only) into one trajectory per row."""
    row_index = np.concatenate([index for index, _ in states])
    order = np.argsort(row_index, kind="stable")
    bounds = np.searchsorted(row_index[order], np.arange(rows + 1))

    def per_row(records):
        flat = np.concatenate(records)[order]
        return [flat[bounds[r] : bounds[r + 1]] for r in range(rows)]

    all_states = per_row([s for _, s in states])
    all_actions = per_row(actions)
    all_chosen = per_row(chosen)
    all_rewards = per_row(rewards)
    all_policies = per_row(policies)
    return [
        Trajectory(
            states=all_states[r],
            actions=all_actions[r],
            behaviour_probs=all_chosen[r],
            rewards=all_rewards[r],
            reached_goal=bool(reached[r]),
            horizon=horizon,
            preferences=all_policies[r],
        )
        for r in range(rows)
    ]
