"""A step after the end of an episode: every single env refuses it in one line, changes
nothing, and steps again after ``reset`` (issue 22, defect 3.7)."""

from __future__ import annotations

import copy
import re

import gymnasium as gym
import numpy as np
import pytest

import pb_envs
from pb_envs.pacman.maze import LEFT, RIGHT, maze
from pb_envs.pacman.state import LEVEL_TICKS, GameState

OVER = re.escape("the episode is over: call reset() before step()")


def corridor_action(observation: np.ndarray) -> int:
    return 1  # straight to the right exit


def mountain_car_action(observation: np.ndarray) -> int:
    return 2 if observation[1] >= 0 else 0  # push along the velocity: the energy pump


def acrobot_action(observation: np.ndarray) -> int:
    return 2 if observation[3] > 0 else 0  # torque along θ2_dot: swings up in 133 steps


def helicopter_action(observation: np.ndarray) -> np.ndarray:
    return np.zeros(4)  # no collective: falls, crashing on vD within 7 steps


CLASSIC_ACTIONS = {
    "CorridorWorld-PB-v0": corridor_action,
    "MountainCar-PB-v0": mountain_car_action,
    "Acrobot-PB-v0": acrobot_action,
    pb_envs.HELICOPTER_ID: helicopter_action,
}


def terminated_classic(env_id: str) -> tuple[gym.Env, np.ndarray]:
    """``gym.make(env_id)`` played to its termination (within the horizon), and the last
    observation."""
    env = gym.make(env_id)
    observation, _ = env.reset(seed=0)
    for _ in range(env.spec.max_episode_steps):
        observation, _, terminated, truncated, _ = env.step(CLASSIC_ACTIONS[env_id](observation))
        if terminated or truncated:
            break
    assert terminated and not truncated
    return env, observation


def pacman_game(env: gym.Env) -> dict[str, np.ndarray]:
    return {name: getattr(env.unwrapped.game, name).copy() for name in GameState.FIELDS}


def assert_same_game(env: gym.Env, before: dict[str, np.ndarray]) -> None:
    for name, values in before.items():
        np.testing.assert_array_equal(getattr(env.unwrapped.game, name), values, err_msg=name)


def lose_the_last_life(env: gym.Env) -> None:
    """Blinky out of the lair, next to Ms. Pac-Man and coming at her, with one life left:
    the next step LEFT is the game over."""
    m = maze()
    s = env.unwrapped.game
    s.lives[0] = 1
    s.lair[0, 0], s.ghosts[0, 0], s.ghost_dirs[0, 0] = 0, m.neighbour[m.pacman_start, LEFT], RIGHT
    _, _, terminated, truncated, info = env.step(LEFT)
    assert terminated and not truncated and info["lives"] == 0


@pytest.mark.parametrize("env_id", CLASSIC_ACTIONS)
def test_a_classic_env_refuses_a_step_after_its_termination_and_changes_nothing(env_id):
    env, observation = terminated_classic(env_id)
    unwrapped = env.unwrapped
    state = unwrapped.state.copy()
    generator = copy.deepcopy(unwrapped.np_random.bit_generator.state)
    for _ in range(2):
        with pytest.raises(RuntimeError, match=f"^{OVER}$"):
            env.step(CLASSIC_ACTIONS[env_id](observation))
    np.testing.assert_array_equal(unwrapped.state, state)
    assert unwrapped.np_random.bit_generator.state == generator
    # A reset starts the next episode, which steps as a fresh env's does.
    fresh = gym.make(env_id)
    for played in (env, fresh):
        observation, _ = played.reset(seed=1)
    steps = [played.step(CLASSIC_ACTIONS[env_id](observation)) for played in (env, fresh)]
    np.testing.assert_array_equal(steps[0][0], steps[1][0])
    assert steps[0][1:] == steps[1][1:]


@pytest.mark.parametrize("env_id", CLASSIC_ACTIONS)
def test_a_placed_state_runs_an_episode_from_it(env_id):
    """Assigning ``state`` (as the tests and the optimal-steps search do) places the env
    in it with its episode running, even after a termination: it steps as a fresh env
    placed there."""
    ended = terminated_classic(env_id)[0].unwrapped
    fresh = gym.make(env_id).unwrapped
    fresh.reset(seed=0)
    start = fresh.state.copy()
    ended.np_random = copy.deepcopy(fresh.np_random)
    steps = []
    for env in (ended, fresh):
        env.state = start.copy()
        steps.append(env.step(CLASSIC_ACTIONS[env_id](start)))
    np.testing.assert_array_equal(steps[0][0], steps[1][0])
    assert steps[0][1:] == steps[1][1:]


@pytest.mark.parametrize("decision", ["tick", "junction"])
def test_pacman_refuses_a_step_after_a_game_over_and_changes_nothing(decision):
    env = gym.make(pb_envs.PACMAN_ID, decision=decision)
    env.reset(seed=0)
    lose_the_last_life(env)
    before = pacman_game(env)
    generator = copy.deepcopy(env.unwrapped.np_random.bit_generator.state)
    for _ in range(2):
        with pytest.raises(RuntimeError, match=f"^{OVER}$"):
            env.step(LEFT)
    assert_same_game(env, before)
    assert env.unwrapped.np_random.bit_generator.state == generator
    env.reset(seed=0)
    _, _, terminated, truncated, info = env.step(LEFT)
    assert not (terminated or truncated) and info["lives"] == 3


@pytest.mark.parametrize("decision", ["tick", "junction"])
def test_pacman_refuses_a_step_after_its_own_truncation_and_changes_nothing(decision):
    """The env truncates itself at the level clock's 4,000 ticks: it knows, and refuses."""
    env = gym.make(pb_envs.PACMAN_ID, decision=decision)
    env.reset(seed=0)
    env.unwrapped.game.level_tick[0] = LEVEL_TICKS - 1
    _, _, terminated, truncated, _ = env.step(LEFT)
    assert truncated and not terminated
    before = pacman_game(env)
    with pytest.raises(RuntimeError, match=f"^{OVER}$"):
        env.unwrapped.step(LEFT)
    assert_same_game(env, before)
    env.reset()
    _, _, terminated, truncated, info = env.step(LEFT)
    assert not (terminated or truncated) and info["level_tick"] >= 1


@pytest.mark.parametrize("env_id", pb_envs.ENV_IDS)
def test_a_step_before_any_reset_is_refused_in_the_shared_words(env_id):
    env = gym.make(env_id).unwrapped
    with pytest.raises(RuntimeError, match=r"^call reset\(\) before step\(\)$"):
        env.step(env.action_space.sample())
