"""The native vector envs: every row follows the single env, NEXT_STEP autoreset."""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest

import pb_envs


def goal_seeking_actions(env_id: str, observations: np.ndarray, rng: np.random.Generator):
    """A noisy controller that reaches the goal often, so that episodes end and restart."""
    if env_id == "CorridorWorld-PB-v0":
        greedy = (observations[:, 0] > 5.0).astype(np.int64)
    elif env_id == "MountainCar-PB-v0":
        greedy = np.where(observations[:, 1] >= 0, 2, 0)
    else:
        greedy = np.where(observations[:, 3] >= 0, 2, 0)
    random = rng.integers(0, 3 if env_id != "CorridorWorld-PB-v0" else 2, size=len(greedy))
    return np.where(rng.random(len(greedy)) < 0.2, random, greedy)


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
@pytest.mark.parametrize("fixed_start", [False, True])
def test_one_row_reproduces_the_single_env_across_autoresets(env_id, fixed_start):
    # Short horizons, so that both terminations and truncations happen.
    horizon = {"CorridorWorld-PB-v0": 30, "MountainCar-PB-v0": 90, "Acrobot-PB-v0": 200}[env_id]
    single = gym.make(env_id, max_episode_steps=horizon, fixed_start=fixed_start)
    vector = gym.make_vec(env_id, num_envs=1, max_episode_steps=horizon, fixed_start=fixed_start)
    rng = np.random.default_rng(7)
    expected, _ = single.reset(seed=9)
    observations, _ = vector.reset(seed=9)
    ends = {"terminated": 0, "truncated": 0}
    for _ in range(1500):
        np.testing.assert_array_equal(observations[0], expected)
        actions = goal_seeking_actions(env_id, observations, rng)
        expected, reward, terminated, truncated, _ = single.step(int(actions[0]))
        observations, rewards, terminateds, truncateds, _ = vector.step(actions)
        np.testing.assert_array_equal(observations[0], expected)
        assert (rewards[0], terminateds[0], truncateds[0]) == (reward, terminated, truncated)
        if terminated or truncated:
            ends["terminated"] += terminated
            ends["truncated"] += truncated and not terminated
            expected, _ = single.reset()
            # NEXT_STEP: the step after the end ignores the action and restarts the row.
            observations, rewards, terminateds, truncateds, _ = vector.step(
                goal_seeking_actions(env_id, observations, rng)
            )
            assert (rewards[0], terminateds[0], truncateds[0]) == (0.0, False, False)
    assert ends["terminated"] >= 2 and ends["truncated"] >= 2


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_each_row_follows_the_single_env_dynamics(env_id):
    n = 64
    vector = gym.make_vec(env_id, num_envs=n)
    rng = np.random.default_rng(1)
    vector.reset(seed=2)
    space = vector.single_observation_space
    # Anywhere in the state space (the clamps included); the corridor's states are [0, 10].
    low, high = ([0.0], [10.0]) if env_id == "CorridorWorld-PB-v0" else (space.low, space.high)
    states = rng.uniform(low, high, size=(n, len(low)))
    actions = rng.integers(0, vector.single_action_space.n, size=n)
    # A single env drawing from a copy of the vector env's generator, row after row,
    # draws what each row draws (the rows take their noise in row order).
    single = gym.make(env_id).unwrapped
    single.reset(seed=0)
    single.np_random = copy.deepcopy(vector.np_random)
    vector.states = states.copy()
    observations, rewards, terminated, truncated, _ = vector.step(actions)
    for row in range(n):
        single.state = states[row].copy()
        observation, reward, done, cut, _ = single.step(int(actions[row]))
        np.testing.assert_array_equal(observations[row], observation)
        assert (rewards[row], terminated[row], truncated[row]) == (reward, done, cut)


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_next_step_autoreset_restarts_only_the_ended_rows(env_id):
    n = 200
    vector = gym.make_vec(env_id, num_envs=n)
    rng = np.random.default_rng(3)
    observations, _ = vector.reset(seed=4)
    space = vector.single_observation_space
    restarted = 0
    for _ in range(400):
        observations, rewards, terminated, truncated, _ = vector.step(
            goal_seeking_actions(env_id, observations, rng)
        )
        if not (terminated | truncated).any():
            continue
        ended = terminated | truncated
        observations, rewards, terminated, truncated, _ = vector.step(
            goal_seeking_actions(env_id, observations, rng)
        )
        assert not terminated[ended].any() and not truncated[ended].any()
        assert (rewards[ended] == 0.0).all()
        assert (vector.steps[ended] == 0).all() and (vector.steps[~ended] > 0).all()
        starts = observations[ended]
        low, high = start_box(env_id)
        assert ((starts >= low) & (starts <= high)).all()
        assert all(space.contains(row) for row in observations)
        restarted += int(ended.sum())
    assert restarted > 20


def start_box(env_id):
    return {
        "CorridorWorld-PB-v0": ([4.0], [6.0]),
        "MountainCar-PB-v0": ([-0.75, -0.025], [-0.25, 0.025]),
        "Acrobot-PB-v0": ([-0.5] * 4, [0.5] * 4),
    }[env_id]


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_vector_truncates_at_the_horizon(env_id):
    horizon = gym.spec(env_id).max_episode_steps
    n = 20
    vector = gym.make_vec(env_id, num_envs=n)
    observations, _ = vector.reset(seed=5)
    for step in range(1, horizon + 2):
        if env_id == "CorridorWorld-PB-v0":
            actions = (observations[:, 0] < 5.0).astype(np.int64)
        else:
            actions = np.ones(n, dtype=np.int64)  # no push: never reaches the goal
        observations, rewards, terminated, truncated, _ = vector.step(actions)
        assert not terminated.any()
        if step <= horizon:
            assert (rewards == -1.0).all()
            assert (truncated == (step == horizon)).all()
        else:
            assert (rewards == 0.0).all() and not truncated.any()
            low, high = start_box(env_id)
            assert ((observations >= low) & (observations <= high)).all()


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_fixed_start_vector_rows_share_one_start(env_id):
    vector = gym.make_vec(env_id, num_envs=5, max_episode_steps=3, fixed_start=True)
    first, _ = vector.reset(seed=1)
    assert (first == first[0]).all()
    for _ in range(3):
        vector.step(np.zeros(5, dtype=np.int64))
    restarted, *_ = vector.step(np.zeros(5, dtype=np.int64))
    np.testing.assert_array_equal(restarted, first)
    np.testing.assert_array_equal(vector.reset()[0], first)
    other, _ = vector.reset(seed=2)
    assert not np.array_equal(other, first)
    single = gym.make(env_id, fixed_start=True)
    np.testing.assert_array_equal(single.reset(seed=1)[0], first[0])


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_same_seed_same_vector_trajectory(env_id):
    def run(seed):
        vector = gym.make_vec(env_id, num_envs=8)
        rng = np.random.default_rng(0)
        observations, _ = vector.reset(seed=seed)
        history = [observations]
        for _ in range(100):
            observations, *_ = vector.step(goal_seeking_actions(env_id, observations, rng))
            history.append(observations)
        return np.array(history)

    np.testing.assert_array_equal(run(3), run(3))
    assert not np.array_equal(run(3), run(4))


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_invalid_vector_actions_are_one_line_errors_and_change_nothing(env_id):
    n = 1000
    vector = gym.make_vec(env_id, num_envs=n)
    vector.reset(seed=0)
    valid = np.zeros(n, dtype=np.int64)
    out_of_range = valid.copy()
    out_of_range[17] = vector.single_action_space.n
    negative = valid.copy()
    negative[3] = -1
    cases = [
        (valid[:-1], r"shape \(999,\) .*expected an integer array of shape \(1000,\)"),
        (valid[:, None], r"shape \(1000, 1\)"),
        (valid.astype(np.float64), r"dtype float64"),
        (out_of_range, rf"invalid action {vector.single_action_space.n} in row 17"),
        (negative, r"invalid action -1 in row 3"),
    ]
    for actions, pattern in cases:
        states = vector.states.copy()
        generator_state = vector.np_random.bit_generator.state
        with pytest.raises(ValueError, match=pattern) as error:
            vector.step(actions)
        message = str(error.value)
        assert "\n" not in message and str(vector.single_action_space) in message
        np.testing.assert_array_equal(vector.states, states)
        assert vector.np_random.bit_generator.state == generator_state
        assert (vector.steps == 0).all()


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_vector_rgb_frames_one_per_row(env_id):
    vector = gym.make_vec(env_id, num_envs=3, render_mode="rgb_array")
    vector.reset(seed=0)
    frames = vector.render()
    width, height = vector.dynamics.screen_size
    assert len(frames) == 3
    for frame in frames:
        assert frame.shape == (height, width, 3) and frame.dtype == np.uint8
    assert (frames[0] != frames[1]).any()


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"num_envs": 0}, r"invalid num_envs 0: expected an int >= 1"),
        ({"num_envs": 2.5}, r"invalid num_envs 2.5"),
        ({"num_envs": 2, "max_episode_steps": 0}, r"invalid max_episode_steps 0"),
    ],
)
def test_invalid_vector_construction(kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        gym.make_vec("MountainCar-PB-v0", **kwargs)
