"""The native vector envs: every row follows the single env; NEXT_STEP autoreset, and
DISABLED autoreset (frozen rows) with masked resets."""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import pb_envs
from pb_envs.classic import ClassicVectorEnv

# Short horizons, so that both terminations and truncations happen.
SHORT_HORIZONS = {"CorridorWorld-PB-v0": 30, "MountainCar-PB-v0": 90, "Acrobot-PB-v0": 200}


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


@pytest.mark.slow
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


# -- DISABLED autoreset and masked resets ----------------------------------------------


def disabled(env_id: str, num_envs: int, **kwargs) -> ClassicVectorEnv:
    return gym.make_vec(env_id, num_envs=num_envs, autoreset_mode=AutoresetMode.DISABLED, **kwargs)


def run_until_some_rows_end(env_id, vector, rng, observations):
    """Step until at least one row has ended and one is still running."""
    for _ in range(5000):
        observations, *_ = vector.step(goal_seeking_actions(env_id, observations, rng))
        if 0 < vector.prev_done.sum() < vector.num_envs:
            return observations
    raise AssertionError("no step left some rows ended and others running")


@pytest.mark.parametrize(
    "mode", [AutoresetMode.DISABLED, "Disabled", AutoresetMode.NEXT_STEP, "NextStep"]
)
def test_autoreset_mode_is_the_instance_metadata(mode):
    expected = AutoresetMode(mode)
    for env_id in pb_envs.CLASSIC_ENV_IDS:
        vector = gym.make_vec(env_id, num_envs=3, autoreset_mode=mode)
        assert vector.metadata["autoreset_mode"] is expected
        other = gym.make_vec(env_id, num_envs=3)
        assert other.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
        assert type(vector).metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
        assert vector.metadata["render_fps"] == type(vector).metadata["render_fps"]


@pytest.mark.parametrize(
    "bad", [AutoresetMode.SAME_STEP, "SameStep", "disabled", "DISABLED", 1, None, True]
)
def test_invalid_autoreset_mode_is_a_one_line_error(bad):
    pattern = r"^invalid autoreset_mode .*: expected AutoresetMode\.NEXT_STEP"
    with pytest.raises(ValueError, match=pattern) as error:
        gym.make_vec("MountainCar-PB-v0", num_envs=2, autoreset_mode=bad)
    assert repr(bad) in str(error.value) and "\n" not in str(error.value)


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_a_frozen_row_does_not_change(env_id):
    vector = disabled(env_id, 8, max_episode_steps=SHORT_HORIZONS[env_id])
    rng = np.random.default_rng(1)
    observations, _ = vector.reset(seed=2)
    observations = run_until_some_rows_end(env_id, vector, rng, observations)
    frozen = vector.prev_done.copy()
    frozen_observations = observations[frozen].copy()
    frozen_steps = vector.steps[frozen].copy()
    running = ~frozen
    running_steps = vector.steps[running].copy()
    for _ in range(5):
        # Every action, the frozen rows' included, varies: they must be ignored.
        observations, rewards, terminated, truncated, _ = vector.step(
            rng.integers(0, vector.single_action_space.n, size=8)
        )
        np.testing.assert_array_equal(observations[frozen], frozen_observations)
        assert (rewards[frozen] == 0.0).all()
        assert not terminated[frozen].any() and not truncated[frozen].any()
        np.testing.assert_array_equal(vector.steps[frozen], frozen_steps)
        assert vector.prev_done[frozen].all()
    # The rows that were running were simulated: their clocks moved on.
    assert (vector.steps[running] > running_steps).all()


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_frozen_rows_draw_nothing_the_live_rows_draw_the_single_env_noise(env_id):
    n = 12
    vector = disabled(env_id, n, max_episode_steps=SHORT_HORIZONS[env_id])
    rng = np.random.default_rng(4)
    observations, _ = vector.reset(seed=4)
    run_until_some_rows_end(env_id, vector, rng, observations)
    frozen = vector.prev_done.copy()
    states = vector.states.copy()
    actions = np.random.default_rng(5).integers(0, vector.single_action_space.n, size=n)
    single = gym.make(env_id).unwrapped
    single.reset(seed=0)
    single.np_random = copy.deepcopy(vector.np_random)
    observations, rewards, terminated, _, _ = vector.step(actions)
    # The live rows, in row order, take the draws a single env would take one after another.
    for row in np.flatnonzero(~frozen):
        single.state = states[row].copy()
        observation, reward, done, _, _ = single.step(int(actions[row]))
        np.testing.assert_array_equal(observations[row], observation)
        assert (rewards[row], terminated[row]) == (reward, done)
    assert vector.np_random.bit_generator.state == single.np_random.bit_generator.state
    np.testing.assert_array_equal(vector.states[frozen], states[frozen])


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_a_step_with_every_row_frozen_leaves_the_generator_untouched(env_id):
    vector = disabled(env_id, 6, max_episode_steps=4)
    vector.reset(seed=3)
    for _ in range(4):
        last, *_ = vector.step(np.ones(6, dtype=np.int64))
    assert vector.prev_done.all()
    states = vector.states.copy()
    generator_state = copy.deepcopy(vector.np_random.bit_generator.state)
    for _ in range(3):
        observations, rewards, terminated, truncated, _ = vector.step(np.zeros(6, dtype=np.int64))
        assert vector.np_random.bit_generator.state == generator_state
        np.testing.assert_array_equal(vector.states, states)
        np.testing.assert_array_equal(observations, last)
        assert (rewards == 0.0).all() and not terminated.any() and not truncated.any()


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
@pytest.mark.parametrize("fixed_start", [False, True])
def test_one_row_reproduces_the_single_env_across_masked_resets(env_id, fixed_start):
    horizon = SHORT_HORIZONS[env_id]
    single = gym.make(env_id, max_episode_steps=horizon, fixed_start=fixed_start)
    vector = disabled(env_id, 1, max_episode_steps=horizon, fixed_start=fixed_start)
    rng = np.random.default_rng(13)
    expected, _ = single.reset(seed=9)
    observations, _ = vector.reset(seed=9)
    restart = {"reset_mask": np.array([True])}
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
            # DISABLED: the row stays where it ended until the masked reset.
            frozen, rewards, terminateds, truncateds, _ = vector.step(actions)
            np.testing.assert_array_equal(frozen[0], expected)
            assert (rewards[0], terminateds[0], truncateds[0]) == (0.0, False, False)
            expected, _ = single.reset()
            observations, _ = vector.reset(options=restart)
    assert ends["terminated"] >= 2 and ends["truncated"] >= 2


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
@pytest.mark.parametrize("mode", [AutoresetMode.DISABLED, AutoresetMode.NEXT_STEP])
def test_a_masked_reset_restarts_exactly_the_masked_rows(env_id, mode):
    n = 7
    vector = gym.make_vec(env_id, num_envs=n, autoreset_mode=mode)
    rng = np.random.default_rng(0)
    observations, _ = vector.reset(seed=1)
    for _ in range(5):
        observations, *_ = vector.step(goal_seeking_actions(env_id, observations, rng))
    mask = np.zeros(n, dtype=bool)
    mask[[1, 4, 5]] = True
    steps = vector.steps.copy()
    replica = copy.deepcopy(vector.np_random)
    restarted, info = vector.reset(options={"reset_mask": mask})
    assert info == {}
    np.testing.assert_array_equal(restarted[~mask], observations[~mask])
    # The masked rows draw their start states in row order, from the env's generator.
    expected = vector.dynamics.observe(vector.dynamics.sample_starts(replica, 3))
    np.testing.assert_array_equal(restarted[mask], expected)
    assert vector.np_random.bit_generator.state == replica.bit_generator.state
    assert (vector.steps[mask] == 0).all()
    np.testing.assert_array_equal(vector.steps[~mask], steps[~mask])
    # With a seed, the generator is reseeded before the draws.
    restarted, _ = vector.reset(seed=8, options={"reset_mask": mask})
    expected = vector.dynamics.observe(vector.dynamics.sample_starts(np.random.default_rng(8), 3))
    np.testing.assert_array_equal(restarted[mask], expected)


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_a_masked_reset_unfreezes_only_its_rows(env_id):
    vector = disabled(env_id, 10, max_episode_steps=SHORT_HORIZONS[env_id])
    rng = np.random.default_rng(3)
    observations, _ = vector.reset(seed=6)
    observations = run_until_some_rows_end(env_id, vector, rng, observations)
    ended = np.flatnonzero(vector.prev_done)
    mask = np.zeros(10, dtype=bool)
    mask[ended[0]] = True
    still_frozen = vector.prev_done & ~mask
    frozen_observations = observations[still_frozen].copy()
    vector.reset(options={"reset_mask": mask})
    assert not vector.prev_done[mask].any() and vector.prev_done[still_frozen].all()
    observations, rewards, *_ = vector.step(goal_seeking_actions(env_id, observations, rng))
    assert vector.steps[ended[0]] == 1 and rewards[ended[0]] != 0.0
    np.testing.assert_array_equal(observations[still_frozen], frozen_observations)


def test_a_masked_reset_clears_a_pending_next_step_autoreset():
    vector = gym.make_vec("MountainCar-PB-v0", num_envs=3, max_episode_steps=2)
    vector.reset(seed=0)
    for _ in range(2):
        vector.step(np.ones(3, dtype=np.int64))
    assert vector.prev_done.all()
    mask = np.array([False, True, False])
    vector.reset(options={"reset_mask": mask})
    _, rewards, *_ = vector.step(np.ones(3, dtype=np.int64))
    # The masked row is simulated (reward -1), the others restart (reward 0).
    assert rewards.tolist() == [0.0, -1.0, 0.0]


@pytest.mark.parametrize(
    ("mask", "pattern"),
    [
        ([True, False, True, False, True], r"of type list"),
        (np.array([1, 0, 1, 0, 1]), r"of shape \(5,\) and dtype int64"),
        (np.ones(4, dtype=bool), r"of shape \(4,\) and dtype bool"),
        (np.ones((5, 1), dtype=bool), r"of shape \(5, 1\)"),
        (np.zeros(5, dtype=bool), r"of shape \(5,\) and dtype bool with no True"),
        (None, r"of type NoneType"),
        (True, r"of type bool"),
    ],
)
def test_bad_reset_masks_are_one_line_errors_and_change_nothing(mask, pattern):
    vector = disabled("CorridorWorld-PB-v0", 5)
    observations, _ = vector.reset(seed=0)
    run_until_some_rows_end("CorridorWorld-PB-v0", vector, np.random.default_rng(0), observations)
    states, steps, done = vector.states.copy(), vector.steps.copy(), vector.prev_done.copy()
    generator_state = copy.deepcopy(vector.np_random.bit_generator.state)
    for seed in (None, 123):
        expected = rf"^invalid reset_mask {pattern}.*: expected a bool"
        with pytest.raises(ValueError, match=expected) as error:
            vector.reset(seed=seed, options={"reset_mask": mask})
        assert "\n" not in str(error.value) and "(5,) with at least one True" in str(error.value)
        np.testing.assert_array_equal(vector.states, states)
        np.testing.assert_array_equal(vector.steps, steps)
        np.testing.assert_array_equal(vector.prev_done, done)
        assert vector.np_random.bit_generator.state == generator_state


def test_a_bad_mask_of_a_big_batch_is_named_on_one_short_line():
    vector = disabled("MountainCar-PB-v0", 10_000)
    vector.reset(seed=0)
    with pytest.raises(ValueError) as error:
        vector.reset(options={"reset_mask": np.zeros(10_000, dtype=bool)})
    assert len(str(error.value)) < 160


def test_a_masked_reset_before_any_reset_is_refused():
    vector = disabled("MountainCar-PB-v0", 3)
    with pytest.raises(RuntimeError, match=r"call reset\(\) without a reset_mask"):
        vector.reset(options={"reset_mask": np.ones(3, dtype=bool)})


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_disabled_fixed_start_restarts_at_the_fixed_start(env_id):
    vector = disabled(env_id, 5, max_episode_steps=3, fixed_start=True)
    first, _ = vector.reset(seed=1)
    assert (first == first[0]).all()
    for _ in range(3):
        vector.step(np.zeros(5, dtype=np.int64))
    assert vector.prev_done.all()
    mask = np.array([True, False, True, True, False])
    restarted, _ = vector.reset(options={"reset_mask": mask})
    np.testing.assert_array_equal(restarted[mask], first[mask])
    assert not np.array_equal(restarted[~mask], first[~mask])
    # A seed draws a new fixed start, the one the single env draws for that seed.
    reseeded, _ = vector.reset(seed=2, options={"reset_mask": mask})
    single = gym.make(env_id, fixed_start=True)
    np.testing.assert_array_equal(reseeded[mask], np.repeat(single.reset(seed=2)[0][None], 3, 0))
    assert not np.array_equal(reseeded[mask][0], first[0])


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_reset_without_a_mask_restarts_every_row_as_next_step_does(env_id):
    frozen_env = disabled(env_id, 4, max_episode_steps=2)
    frozen_env.reset(seed=5)
    for _ in range(3):
        frozen_env.step(np.zeros(4, dtype=np.int64))
    assert frozen_env.prev_done.all()
    observations, _ = frozen_env.reset(seed=6)
    expected, _ = gym.make_vec(env_id, num_envs=4).reset(seed=6)
    np.testing.assert_array_equal(observations, expected)
    assert not frozen_env.prev_done.any() and (frozen_env.steps == 0).all()
    _, rewards, *_ = frozen_env.step(np.zeros(4, dtype=np.int64))
    assert (rewards != 0.0).all()


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_a_row_truncated_at_the_horizon_reports_it_once_then_freezes(env_id):
    vector = disabled(env_id, 3, max_episode_steps=5)
    observations, _ = vector.reset(seed=0)
    truncations = np.zeros(3, dtype=np.int64)
    for _ in range(12):
        if env_id == "CorridorWorld-PB-v0":
            actions = (observations[:, 0] < 5.0).astype(np.int64)
        else:
            actions = np.ones(3, dtype=np.int64)
        observations, _, terminated, truncated, _ = vector.step(actions)
        assert not terminated.any()
        truncations += truncated
    assert truncations.tolist() == [1, 1, 1]
    assert (vector.steps == 5).all()
