"""Invariants of the classic envs over random seeds, states and action sequences (hypothesis)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pb_envs

env_ids = st.sampled_from(pb_envs.CLASSIC_ENV_IDS)
seeds = st.integers(0, 2**32 - 1)


def assert_inside(space, observations):
    assert observations.dtype == space.dtype
    assert np.isfinite(observations).all()
    assert ((observations >= space.low) & (observations <= space.high)).all()


@settings(max_examples=15, deadline=None)
@given(
    env_id=env_ids,
    seed=seeds,
    actions=st.lists(st.integers(0, 2), min_size=1, max_size=300),
    action_seed=seeds,
)
def test_single_env_observations_stay_in_space(env_id, seed, actions, action_seed):
    env = gym.make(env_id)
    observation, _ = env.reset(seed=seed)
    assert env.observation_space.contains(observation)
    # The drawn sequence, then a long random tail past every horizon (and so past a reset).
    tail = np.random.default_rng(action_seed).integers(0, 3, size=2100)
    for action in [*actions, *tail.tolist()]:
        observation, reward, terminated, truncated, _ = env.step(action % env.action_space.n)
        assert env.observation_space.contains(observation)
        assert np.isfinite(observation).all()
        assert isinstance(reward, float) and reward in (-1.0, 0.0, 1.0)
        if terminated or truncated:
            observation, _ = env.reset()


@pytest.mark.slow
@settings(max_examples=10, deadline=None)
@given(env_id=env_ids, seed=seeds, action_seed=seeds, num_envs=st.integers(1, 64))
def test_vector_env_observations_stay_in_space_over_long_runs(env_id, seed, action_seed, num_envs):
    vector = gym.make_vec(env_id, num_envs=num_envs)
    space = vector.single_observation_space
    rng = np.random.default_rng(action_seed)
    observations, _ = vector.reset(seed=seed)
    assert_inside(space, observations)
    # Long enough for the horizons (and so the autoresets) of every domain.
    for _ in range(2100):
        observations, rewards, *_ = vector.step(
            rng.integers(0, vector.single_action_space.n, size=num_envs)
        )
        assert_inside(space, observations)
        assert np.isin(rewards, (-1.0, 0.0, 1.0)).all()


@settings(max_examples=60, deadline=None)
@given(
    env_id=st.sampled_from(["MountainCar-PB-v0", "Acrobot-PB-v0"]),
    fractions=st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4),
    actions=st.lists(st.integers(0, 2), min_size=1, max_size=50),
)
def test_any_state_of_the_space_steps_inside_the_space(env_id, fractions, actions):
    """From any point of the space (the clamps and velocity limits included)."""
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    space = env.observation_space
    env.state = space.low + np.array(fractions[: space.shape[0]]) * (space.high - space.low)
    for action in actions:
        observation, _, terminated, *_ = env.step(action)
        assert_inside(space, observation[None])
        if terminated:
            # Past the goal too: placed in the state it reached, the env steps on from it.
            env.state = env.state
