"""The three classic single envs against their spec (shared/specs/classic-domains.md)."""

from __future__ import annotations

import math
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.classic_control import MountainCarEnv as GymnasiumMountainCar
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode

import pb_envs
from pb_core.scoring import HOVERING_STEPS, STEPS_TO_GOAL, scoring_of
from pb_envs.acrobot import AcrobotEnv, AcrobotVectorEnv
from pb_envs.classic import ClassicEnv, ClassicVectorEnv
from pb_envs.corridor_world import CorridorWorldEnv, CorridorWorldVectorEnv
from pb_envs.mountain_car import MountainCarDynamics, MountainCarEnv, MountainCarVectorEnv

CLASSES = {
    "CorridorWorld-PB-v0": (CorridorWorldEnv, CorridorWorldVectorEnv, 200),
    "MountainCar-PB-v0": (MountainCarEnv, MountainCarVectorEnv, 2000),
    "Acrobot-PB-v0": (AcrobotEnv, AcrobotVectorEnv, 2000),
}


def placed(env_id: str, state, seed: int = 0, **kwargs) -> gym.Env:
    """An unwrapped env, reset with ``seed``, then put in ``state``."""
    env = gym.make(env_id, **kwargs).unwrapped
    env.reset(seed=seed)
    env.state = np.array(state, dtype=np.float64)
    return env


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_check_env_passes_without_warnings(env_id):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(gym.make(env_id).unwrapped)
    assert [str(w.message) for w in caught] == []


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_registration_and_native_vector_env(env_id):
    single_class, vector_class, horizon = CLASSES[env_id]
    assert env_id in gym.registry
    env = gym.make(env_id)
    assert type(env.unwrapped) is single_class
    assert env.spec.max_episode_steps == horizon
    vector = gym.make_vec(env_id, num_envs=7)
    assert type(vector) is vector_class
    assert vector.num_envs == 7
    assert vector.max_episode_steps == horizon
    assert vector.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert vector.single_observation_space == env.observation_space
    assert vector.single_action_space == env.action_space
    # One horizon per domain: its module's HORIZON, registered and the vector default.
    assert horizon == sys.modules[single_class.__module__].HORIZON
    assert pb_envs.CLASSIC_ENVS[env_id][2] == horizon
    assert vector_class(num_envs=2).max_episode_steps == horizon


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_episodes_are_scored_in_steps_to_goal(env_id):
    assert scoring_of(gym.make(env_id)) == STEPS_TO_GOAL
    assert scoring_of(gym.make_vec(env_id, 3)) == STEPS_TO_GOAL
    assert scoring_of(gym.make_vec(env_id, 3, autoreset_mode="Disabled")) == STEPS_TO_GOAL


def test_both_envs_declare_the_scoring_of_their_dynamics():
    class HoveringCar(MountainCarDynamics):
        episode_scoring = HOVERING_STEPS

    assert scoring_of(ClassicEnv(HoveringCar())) == HOVERING_STEPS
    assert scoring_of(ClassicVectorEnv(HoveringCar(), 2, 10)) == HOVERING_STEPS
    # Each instance carries its own metadata: the classes' are untouched.
    assert "episode_scoring" not in ClassicEnv.metadata
    assert "episode_scoring" not in ClassicVectorEnv.metadata
    assert scoring_of(gym.make("MountainCar-PB-v0")) == STEPS_TO_GOAL


def test_mountain_car_matches_gymnasium_for_1000_steps():
    rng = np.random.default_rng(3)
    # Bursts of one push, long enough to swing to the left wall and up to the goal.
    actions = np.repeat(rng.integers(0, 3, size=50), 20)
    ours = placed("MountainCar-PB-v0", [-0.5, 0.0])
    theirs = GymnasiumMountainCar()
    theirs.reset(seed=0)
    theirs.state = np.array([-0.5, 0.0])
    positions = []
    for action in actions:
        observation, _, terminated, *_ = ours.step(int(action))
        if terminated:
            # Past the goal too: placed in the state it reached, the env steps on from it.
            ours.state = ours.state
        theirs.step(int(action))
        np.testing.assert_allclose(observation, theirs.state, rtol=0, atol=1e-12)
        positions.append(observation[0])
    positions = np.array(positions)
    assert (positions == -1.2).any(), "the sequence must hit the left wall clamp"
    assert (positions >= 0.5).any(), "the sequence must visit the goal region"


def acrobot_step_by_hand(state, torque, coupling_sign):
    """One Acrobot step written out from the spec's equations in plain Python."""
    m1 = m2 = l1 = l2 = 1.0
    lc1 = lc2 = 0.5
    i1 = i2 = 1.0
    g, dt = 9.8, 0.05
    t1, t2, w1, w2 = state
    for _ in range(4):
        d1 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * math.cos(t2)) + i1 + i2
        d2 = m2 * (lc2**2 + l1 * lc2 * math.cos(t2)) + i2
        phi2 = m2 * lc2 * g * math.cos(t1 + t2 - math.pi / 2)
        phi1 = (
            -m2 * l1 * lc2 * w2**2 * math.sin(t2)
            + coupling_sign * m2 * l1 * lc2 * w1 * w2 * math.sin(t2)
            + (m1 * lc1 + m2 * l1) * g * math.cos(t1 - math.pi / 2)
            + phi2
        )
        a2 = (torque + d2 / d1 * phi1 - m2 * l1 * lc2 * w1**2 * math.sin(t2) - phi2) / (
            m2 * lc2**2 + i2 - d2**2 / d1
        )
        a1 = -(d2 * a2 + phi1) / d1
        w1 += a1 * dt
        w2 += a2 * dt
        t1 += w1 * dt
        t2 += w2 * dt
    w1 = max(-4 * math.pi, min(4 * math.pi, w1))
    w2 = max(-9 * math.pi, min(9 * math.pi, w2))
    if abs(t2) > math.pi:
        t2, w2 = math.copysign(math.pi, t2), 0.0
    if abs(t1) > math.pi:
        t1, w1 = math.copysign(math.pi, t1), 0.0
    height = -(l1 * math.cos(t1) + l2 * math.cos(t1 + t2))
    return [t1, t2, w1, w2], height


@pytest.mark.parametrize(
    ("state", "action"),
    [([0.3, -0.2, 1.5, -2.0], 2), ([-0.4, 0.45, -0.8, 3.0], 0), ([1.0, -1.5, -3.0, 4.0], 1)],
)
def test_acrobot_step_matches_the_spec_by_hand(state, action):
    results = {}
    for dynamics, sign in (("authors", 2.0), ("book", -2.0)):
        expected, height = acrobot_step_by_hand(state, action - 1.0, sign)
        env = placed("Acrobot-PB-v0", state, dynamics=dynamics)
        observation, reward, terminated, truncated, _ = env.step(action)
        np.testing.assert_allclose(observation, expected, rtol=0, atol=1e-12)
        assert terminated == (height > 1.0)
        assert reward == (1.0 if height > 1.0 else -1.0)
        assert truncated is False
        results[dynamics] = observation
    assert np.abs(results["authors"] - results["book"]).max() > 1e-3


def test_acrobot_clamps_angles_and_velocities():
    # Fast enough to pass ±π within the step and to exceed both velocity limits.
    env = placed("Acrobot-PB-v0", [3.1, 3.1, 12.5, 28.0])
    observation, *_ = env.step(2)
    expected, _ = acrobot_step_by_hand([3.1, 3.1, 12.5, 28.0], 1.0, 2.0)
    np.testing.assert_allclose(observation, expected, rtol=0, atol=1e-12)
    assert observation[0] == np.pi and observation[2] == 0.0
    assert observation[1] == np.pi and observation[3] == 0.0


def test_invalid_acrobot_dynamics_is_a_clear_error():
    with pytest.raises(ValueError, match=r"invalid dynamics 'textbook': expected one of authors"):
        gym.make("Acrobot-PB-v0", dynamics="textbook")


def test_corridor_step_is_the_spec_step_with_the_env_noise():
    for seed in range(20):
        env = gym.make("CorridorWorld-PB-v0").unwrapped
        start, _ = env.reset(seed=seed)
        replica = np.random.default_rng(seed)  # what reset(seed=...) seeds np_random with
        np.testing.assert_array_equal(start, replica.uniform(4.0, 6.0, size=(1, 1))[0])
        action = seed % 2
        observation, *_ = env.step(action)
        expected = start[0] + 0.2 * (2 * action - 1) + 0.2 * replica.standard_normal(1)[0]
        assert observation[0] == pytest.approx(expected, abs=1e-12)


def test_corridor_displacement_distribution():
    n = 20000
    vector = gym.make_vec("CorridorWorld-PB-v0", num_envs=n)
    starts, _ = vector.reset(seed=5)
    for action, mean in ((0, -0.2), (1, 0.2)):
        vector.states = starts.copy()
        observations, *_ = vector.step(np.full(n, action))
        displacement = observations[:, 0] - starts[:, 0]
        # 5 standard errors: mean se = 0.2/sqrt(n); sd se ≈ 0.2/sqrt(2n).
        assert abs(displacement.mean() - mean) < 5 * 0.2 / math.sqrt(n)
        assert abs(displacement.std(ddof=1) - 0.2) < 5 * 0.2 / math.sqrt(2 * n)
        skewness = ((displacement - displacement.mean()) ** 3).mean() / displacement.std() ** 3
        assert abs(skewness) < 5 * math.sqrt(6 / n)


@pytest.mark.parametrize(
    ("env_id", "low", "high"),
    [
        ("CorridorWorld-PB-v0", [4.0], [6.0]),
        ("MountainCar-PB-v0", [-0.75, -0.025], [-0.25, 0.025]),
        ("Acrobot-PB-v0", [-0.5] * 4, [0.5] * 4),
    ],
)
def test_start_distribution_is_uniform_on_its_box(env_id, low, high):
    n = 20000
    starts, _ = gym.make_vec(env_id, num_envs=n).reset(seed=11)
    low, high = np.array(low), np.array(high)
    width = high - low
    assert starts.shape == (n, len(low))
    assert ((starts >= low) & (starts <= high)).all()
    # Uniform(low, high): mean (low+high)/2, variance width²/12; 5 standard errors.
    mean_se = width / math.sqrt(12 * n)
    np.testing.assert_array_less(np.abs(starts.mean(0) - (low + high) / 2), 5 * mean_se)
    variance = width**2 / 12
    variance_se = np.sqrt((width**4 / 80 - variance**2) / n)
    np.testing.assert_array_less(np.abs(starts.var(0, ddof=1) - variance), 5 * variance_se)
    # Single env starts come from the same distribution.
    env = gym.make(env_id)
    single = np.array([env.reset(seed=seed)[0] for seed in range(300)])
    assert ((single >= low) & (single <= high)).all()
    assert (single.std(0) > width / 5).all()


def test_mountain_car_goal_detection_and_rewards():
    env = placed("MountainCar-PB-v0", [0.49, 0.015])
    observation, reward, terminated, truncated, _ = env.step(2)
    assert observation[0] >= 0.5
    assert (reward, terminated, truncated) == (1.0, True, False)
    # The goal needs no positive velocity: x' >= 0.5 is enough.
    env = placed("MountainCar-PB-v0", [0.6, -0.002])
    observation, reward, terminated, _, _ = env.step(1)
    assert observation[1] < 0 and observation[0] >= 0.5
    assert (reward, terminated) == (1.0, True)
    env = placed("MountainCar-PB-v0", [0.49, 0.005])
    observation, reward, terminated, _, _ = env.step(0)
    assert observation[0] < 0.5
    assert (reward, terminated) == (-1.0, False)


def test_acrobot_goal_detection_and_rewards():
    just_below = 2 * math.pi / 3 - 0.02  # θ2 = 0: tip height -2·cos θ1, 1 at θ1 = 2π/3
    env = placed("Acrobot-PB-v0", [just_below, 0.0, 2.0, 0.0])
    observation, reward, terminated, truncated, _ = env.step(1)
    assert pb_envs.acrobot.tip_height(observation[0], observation[1]) > 1.0
    assert (reward, terminated, truncated) == (1.0, True, False)
    env = placed("Acrobot-PB-v0", [just_below, 0.0, 0.0, 0.0])
    observation, reward, terminated, _, _ = env.step(1)
    assert pb_envs.acrobot.tip_height(observation[0], observation[1]) < 1.0
    assert (reward, terminated) == (-1.0, False)


def test_corridor_exit_detection_and_rewards():
    exits = stays = 0
    for seed in range(200):
        position = [0.05, 9.95][seed % 2]
        env = placed("CorridorWorld-PB-v0", [position], seed=seed)
        observation, reward, terminated, truncated, _ = env.step(seed % 2)
        exited = observation[0] <= 0.0 or observation[0] >= 10.0
        assert terminated == exited
        assert reward == (0.0 if exited else -1.0)
        assert truncated is False
        exits += exited
        stays += not exited
    # P(exit) = P(ε < 0.75) ≈ 0.77: 155 of 200 expected, sd 6.
    assert exits > 125 and stays > 0


def centre_seeking(env_id, observation, step):
    """A policy that never reaches the goal of its domain."""
    if env_id == "CorridorWorld-PB-v0":
        return int(observation[0] < 5.0)
    return 1  # Mountain Car and Acrobot without a push stay near the bottom


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_time_limit_truncates_at_the_horizon(env_id):
    horizon = CLASSES[env_id][2]
    env = gym.make(env_id)
    observation, _ = env.reset(seed=3)
    for step in range(1, horizon + 1):
        observation, reward, terminated, truncated, _ = env.step(
            centre_seeking(env_id, observation, step)
        )
        assert not terminated
        assert reward == -1.0
        assert truncated == (step == horizon)


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_same_seed_same_trajectory(env_id):
    def trajectory(seed):
        env = gym.make(env_id)
        actions = np.random.default_rng(0).integers(0, env.action_space.n, size=300)
        observations = [env.reset(seed=seed)[0]]
        for action in actions:
            observation, _, terminated, truncated, _ = env.step(int(action))
            observations.append(observation)
            if terminated or truncated:
                observations.append(env.reset()[0])
        return np.array(observations)

    np.testing.assert_array_equal(trajectory(42), trajectory(42))
    assert not np.array_equal(trajectory(42)[0], trajectory(43)[0])


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_fixed_start_reuses_the_start_until_reseeded(env_id):
    env = gym.make(env_id, fixed_start=True)
    first, _ = env.reset(seed=1)
    for _ in range(3):
        for _ in range(5):
            env.step(0)
        again, _ = env.reset()
        np.testing.assert_array_equal(again, first)
    other, _ = env.reset(seed=2)
    assert not np.array_equal(other, first)
    np.testing.assert_array_equal(env.reset()[0], other)
    np.testing.assert_array_equal(env.reset(seed=1)[0], first)
    # Without fixed_start every reset draws a new state.
    free = gym.make(env_id)
    starts = [free.reset(seed=1)[0]] + [free.reset()[0] for _ in range(3)]
    assert len({tuple(s) for s in starts}) == 4
    np.testing.assert_array_equal(starts[0], first)


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_invalid_action_is_a_one_line_error_and_changes_nothing(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    for bad in (env.action_space.n, -1, 1.5, "1", None, np.float64(1.0), np.array([1])):
        state = env.state.copy()
        generator_state = env.np_random.bit_generator.state
        with pytest.raises(ValueError) as error:
            env.step(bad)
        message = str(error.value)
        assert "\n" not in message
        assert repr(bad) in message and str(env.action_space) in message
        np.testing.assert_array_equal(env.state, state)
        assert env.np_random.bit_generator.state == generator_state


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_human_render_opens_a_window(env_id):
    import pygame

    env = gym.make(env_id, render_mode="human")
    env.reset(seed=0)
    window = pygame.display.get_surface()
    assert window is not None
    assert window.get_size() == env.unwrapped.dynamics.screen_size
    assert env.render() is None
    env.step(1)
    env.close()
    assert not pygame.display.get_init()


@pytest.mark.parametrize(
    ("env_id", "other_state"),
    [
        ("CorridorWorld-PB-v0", [8.0]),
        ("MountainCar-PB-v0", [0.3, 0.01]),
        ("Acrobot-PB-v0", [1.5, -1.0, 0.0, 0.0]),
    ],
)
def test_rgb_array_frames_follow_the_state(env_id, other_state):
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    width, height = env.unwrapped.dynamics.screen_size
    assert frame.shape == (height, width, 3) and frame.dtype == np.uint8
    assert frame.min() < frame.max()
    np.testing.assert_array_equal(env.render(), frame)
    env.unwrapped.state = np.array(other_state)
    moved = env.render()
    assert moved.shape == frame.shape
    assert (moved != frame).any(axis=2).sum() > 50
    env.close()


def test_render_mode_is_validated():
    with pytest.raises(ValueError, match=r"invalid render_mode 'ascii'"):
        MountainCarEnv(render_mode="ascii")
    with pytest.raises(ValueError, match=r"invalid render_mode 'human'"):
        MountainCarVectorEnv(num_envs=2, render_mode="human")
