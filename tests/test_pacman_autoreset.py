"""The Pac-Man vector env's autoreset modes: DISABLED freezes ended rows until a masked reset."""

import copy
import re

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import pb_envs  # noqa: F401  (registers PacMan-PB-v0)
from pb_envs.pacman.env import PacManEnv, PacManVectorEnv
from pb_envs.pacman.ghosts import random_ghosts
from pb_envs.pacman.maze import LEFT
from pb_envs.pacman.observations import features
from pb_envs.pacman.play import play
from pb_envs.pacman.state import GameState

INFO_KEYS = ("score", "lives", "level_tick", "pills_left", "ticks", "goal_reached")


def raises_exactly(message):
    return pytest.raises(ValueError, match=f"^{re.escape(message)}$")


def assert_games_equal(a: GameState, b: GameState) -> None:
    for name in GameState.FIELDS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


@pytest.mark.slow
@pytest.mark.parametrize("decision", ["tick", "junction"])
def test_a_one_row_disabled_env_plays_the_single_env(decision):
    """Episode after episode from one seed and one list of actions: the single env with
    reset() between episodes, and one row that freezes and restarts by a masked reset."""
    actions = np.random.default_rng(1).integers(0, 5, size=2500 if decision == "tick" else 400)
    single = PacManEnv(decision=decision)
    vector = PacManVectorEnv(1, decision=decision, autoreset_mode=AutoresetMode.DISABLED)
    obs, _ = single.reset(seed=4)
    vector_obs, _ = vector.reset(seed=4)
    np.testing.assert_array_equal(vector_obs[0], obs)
    episodes = 0
    for action in actions:
        obs, reward, terminated, truncated, info = single.step(int(action))
        vector_obs, rewards, terminateds, truncateds, infos = vector.step(np.array([action]))
        np.testing.assert_array_equal(vector_obs[0], obs)
        assert (rewards[0], terminateds[0], truncateds[0]) == (reward, terminated, truncated)
        assert all(infos[key][0] == info[key] for key in INFO_KEYS)
        if terminated or truncated:
            episodes += 1
            draws = vector.np_random.bit_generator.state
            for ignored in (0, 3):
                frozen_obs, rewards, terminateds, truncateds, infos = vector.step(
                    np.array([ignored])
                )
                np.testing.assert_array_equal(frozen_obs, vector_obs)
                assert rewards[0] == 0 and not terminateds[0] and not truncateds[0]
                assert not infos["goal_reached"][0] and infos["ticks"][0] == 0
                assert infos["level_tick"][0] == info["level_tick"]
            assert vector.np_random.bit_generator.state == draws
            obs, _ = single.reset()
            vector_obs, _ = vector.reset(options={"reset_mask": np.array([True])})
            np.testing.assert_array_equal(vector_obs[0], obs)
    assert episodes >= 1


@pytest.mark.slow
def test_frozen_rows_draw_nothing_and_the_others_play_as_a_batch_without_them():
    """Every step equals the game played on the batch of the rows still running only,
    from the same generator: frozen rows are neither played nor observed nor drawn for."""
    n = 6
    vector = PacManVectorEnv(n, autoreset_mode="Disabled")
    obs, _ = vector.reset(seed=2)
    vector.game.lives[:] = 1  # one life each: the rows end soon and at different times
    games, rng = vector.game.copy(), copy.deepcopy(vector.np_random)
    observed = []  # how many games each step observes

    def observe(s: GameState) -> np.ndarray:
        observed.append(len(s))
        return features(s)

    vector._observe = observe
    actions = np.random.default_rng(2).integers(0, 5, size=(4000, n))
    frozen = np.zeros(n, dtype=bool)
    ended_at = {}
    for t, row_actions in enumerate(actions):
        live = np.flatnonzero(~frozen)
        running = games.take(live)
        rewards, _, _ = play(running, row_actions[live], rng, random_ghosts, "tick")
        games.put(live, running)
        before = obs.copy()
        obs, reward, terminated, truncated, info = vector.step(row_actions)
        assert_games_equal(vector.game, games)
        assert vector.np_random.bit_generator.state == rng.bit_generator.state
        np.testing.assert_array_equal(obs[live], features(running))
        np.testing.assert_array_equal(reward[live], rewards)
        np.testing.assert_array_equal(terminated[live], running.terminated)
        np.testing.assert_array_equal(obs[frozen], before[frozen])
        assert not (reward[frozen].any() or terminated[frozen].any() or truncated[frozen].any())
        assert not info["ticks"][frozen].any()
        assert observed.pop() == len(live) and not observed
        for row in np.flatnonzero(terminated | truncated):
            ended_at[int(row)] = t
        frozen |= terminated | truncated
        if frozen.all():
            break
    assert frozen.all() and len(set(ended_at.values())) >= 3
    draws, last = vector.np_random.bit_generator.state, obs.copy()
    for _ in range(2):
        again, reward, terminated, truncated, info = vector.step(actions[0])
        np.testing.assert_array_equal(again, last)
        assert not (reward.any() or terminated.any() or truncated.any() or info["ticks"].any())
        again[:] = 0  # the returned batch is the caller's: writing to it changes nothing
    assert vector.np_random.bit_generator.state == draws and not observed
    assert_games_equal(vector.game, games)


@pytest.mark.parametrize("mode", [AutoresetMode.DISABLED, AutoresetMode.NEXT_STEP])
def test_a_masked_reset_restarts_exactly_the_masked_rows(mode):
    vector = PacManVectorEnv(4, max_episode_steps=150, autoreset_mode=mode)
    vector.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(100):
        obs, *_ = vector.step(rng.integers(0, 5, size=4))
    games, draws = vector.game.copy(), vector.np_random.bit_generator.state
    mask = np.array([False, True, False, True])
    restarted, info = vector.reset(options={"reset_mask": mask})
    assert_games_equal(vector.game.take(mask), GameState(2))
    assert_games_equal(vector.game.take(~mask), games.take(~mask))
    np.testing.assert_array_equal(restarted[mask], np.stack([PacManEnv().reset(seed=0)[0]] * 2))
    np.testing.assert_array_equal(restarted[~mask], obs[~mask])
    assert info["level_tick"].tolist() == [100, 0, 100, 0]
    assert vector.np_random.bit_generator.state == draws  # no seed: the generator runs on
    for _ in range(50):
        _, _, terminated, truncated, info = vector.step(rng.integers(0, 5, size=4))
    # The step counters of the restarted rows started again: only rows 0 and 2 hit 150.
    assert truncated.tolist() == [True, False, True, False] and not terminated.any()
    vector.reset(seed=9, options={"reset_mask": np.array([True, False, False, False])})
    assert vector.np_random.bit_generator.state == np.random.default_rng(9).bit_generator.state
    assert vector.game.level_tick.tolist() == [0, 50, 150, 50]


def test_bad_reset_masks_are_clear_errors_and_change_nothing():
    vector = PacManVectorEnv(3, autoreset_mode="Disabled")
    with pytest.raises(RuntimeError, match=r"^call reset\(\) without a reset_mask"):
        vector.reset(options={"reset_mask": np.ones(3, dtype=bool)})
    vector.reset(seed=0)
    for _ in range(10):
        vector.step(np.full(3, LEFT))
    games, draws = vector.game.copy(), vector.np_random.bit_generator.state
    bad = {
        "of type list": [True, False, True],
        "of shape (3,) and dtype int64": np.array([1, 0, 1]),
        "of shape (2,) and dtype bool": np.array([True, False]),
        "of shape (3,) and dtype bool with no True": np.zeros(3, dtype=bool),
        "of type NoneType": None,
    }
    for shown, mask in bad.items():
        with raises_exactly(
            f"invalid reset_mask {shown}: expected a bool numpy array of shape (3,) "
            "with at least one True"
        ):
            vector.reset(seed=5, options={"reset_mask": mask})
    assert vector.np_random.bit_generator.state == draws  # not reseeded either
    assert_games_equal(vector.game, games)
    assert vector.steps.tolist() == [10, 10, 10]


def test_the_autoreset_mode_argument():
    assert PacManVectorEnv(2).metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    for given in (AutoresetMode.DISABLED, "Disabled"):
        vector = gym.make_vec("PacMan-PB-v0", num_envs=2, autoreset_mode=given)
        assert vector.autoreset_mode is AutoresetMode.DISABLED
        assert vector.metadata["autoreset_mode"] is AutoresetMode.DISABLED
    # Each instance has its own metadata: the class keeps the default.
    assert PacManVectorEnv.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    next_step = PacManVectorEnv(2, autoreset_mode="NextStep")
    assert next_step.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    bad = {"<AutoresetMode.SAME_STEP: 'SameStep'>": AutoresetMode.SAME_STEP,
           "'disabled'": "disabled", "1": 1}
    for shown, mode in bad.items():
        with raises_exactly(
            f"invalid autoreset_mode {shown}: expected AutoresetMode.NEXT_STEP or "
            "AutoresetMode.DISABLED (or 'NextStep' or 'Disabled')"
        ):
            PacManVectorEnv(2, autoreset_mode=mode)
