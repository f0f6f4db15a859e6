"""The PettingZoo env of Ms. Pac-Man and the four ghosts."""

import numpy as np
import pytest
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, render_test
from pettingzoo.utils import parallel_to_aec

from pb_core.scoring import GAME_SCORE
from pb_envs import pacman_parallel_v0
from pb_envs.pacman import parallel
from pb_envs.pacman.env import PacManEnv
from pb_envs.pacman.maze import LEFT, NEUTRAL, RIGHT, UP, maze
from pb_envs.pacman_parallel_v0 import GHOSTS, PACMAN


def test_parallel_api():
    parallel_api_test(pacman_parallel_v0.parallel_env(), num_cycles=300)


def test_aec_api():
    api_test(parallel_to_aec(pacman_parallel_v0.parallel_env()), num_cycles=300)
    api_test(pacman_parallel_v0.env(), num_cycles=100)


@pytest.mark.slow
def test_parallel_seed():
    parallel_seed_test(pacman_parallel_v0.parallel_env, num_cycles=300)


def test_render():
    render_test(pacman_parallel_v0.env)


def test_rewards_are_zero_sum_and_pacman_plays_as_in_the_gymnasium_env():
    """With NEUTRAL ghost actions (always a fall-through) the game is the random-ghost
    game of ``PacManEnv`` under the same seed: the ghosts' own draws decide."""
    par = pacman_parallel_v0.parallel_env()
    single = PacManEnv(ghosts=lambda state, deciding, uniforms: np.full((1, 4), NEUTRAL))
    obs, infos = par.reset(seed=3)
    single_obs, _ = single.reset(seed=3)
    rng = np.random.default_rng(3)
    total = 0.0
    for _ in range(600):
        action = int(rng.integers(5))
        obs, rewards, _, _, infos = par.step({PACMAN: action})
        single_obs, reward, *_ = single.step(action)
        np.testing.assert_array_equal(obs[PACMAN], single_obs)
        assert rewards[PACMAN] == reward
        assert all(rewards[ghost] == -reward for ghost in GHOSTS)
        total += reward
        if not par.agents:
            break
    assert total > 0 and infos[PACMAN]["score"] == total


def test_ghosts_choose_only_at_decision_points():
    par = pacman_parallel_v0.parallel_env()
    m = maze()
    blinky = "ghost_0"
    # Blinky is on the exit node after 40 ticks; asked LEFT there, he goes left; in
    # the corridor that follows, his actions are ignored.
    par.reset(seed=0)
    for _ in range(40):
        obs, _, _, _, infos = par.step({})
    assert obs[blinky][10] == 1  # decides on the next step
    np.testing.assert_array_equal(infos[blinky]["action_mask"], [0, 1, 0, 1, 1])
    obs, *_ = par.step({blinky: LEFT})
    exit_x, exit_y = m.xy[m.ghost_exit]
    assert tuple(m.xy[par.game.ghosts[0, 0]]) == (exit_x - 1, exit_y)
    assert obs[blinky][10] == 0
    np.testing.assert_array_equal(obs[blinky][11:], [0, 0, 0, 1])  # heading LEFT
    obs, *_ = par.step({blinky: RIGHT})  # a reversal, and not a decision point: ignored
    assert tuple(m.xy[par.game.ghosts[0, 0]]) == (exit_x - 2, exit_y)
    obs, *_ = par.step({blinky: UP})
    assert tuple(m.xy[par.game.ghosts[0, 0]]) == (exit_x - 3, exit_y)


def test_max_cycles_truncates_everyone():
    par = pacman_parallel_v0.parallel_env(max_cycles=25)
    par.reset(seed=1)
    for _ in range(24):
        _, _, terminated, truncated, _ = par.step({})
        assert not any(truncated.values())
    _, _, terminated, truncated, _ = par.step({})
    assert all(truncated.values()) and not any(terminated.values()) and par.agents == []
    with pytest.raises(RuntimeError, match="reset"):
        par.step({})


def test_state_is_the_grid():
    par = pacman_parallel_v0.parallel_env()
    par.reset(seed=0)
    state = par.state()
    assert par.state_space.contains(state) and state[3].sum() == 1


def test_bad_actions_are_clear_errors():
    par = pacman_parallel_v0.parallel_env()
    par.reset(seed=0)
    with pytest.raises(
        ValueError, match=r"^invalid action 9 for ghost_2: expected an element of Discrete\(5\)$"
    ):
        par.step({"ghost_2": 9})
    with pytest.raises(ValueError, match=r"^invalid agent 'ghost_7': expected one of"):
        par.step({"ghost_7": 0})
    with pytest.raises(ValueError, match=r"^invalid max_cycles 0: expected an int >= 1$"):
        pacman_parallel_v0.parallel_env(max_cycles=0)
    assert par.game.level_tick[0] == 0


def test_the_versioned_module_re_exports_the_env():
    for name in pacman_parallel_v0.__all__:
        assert getattr(pacman_parallel_v0, name) is getattr(parallel, name), name
    assert {"parallel_env", "env", "PacManParallelEnv", "deciding_next"} <= set(
        pacman_parallel_v0.__all__
    )
    assert isinstance(pacman_parallel_v0.parallel_env(), parallel.PacManParallelEnv)


def test_a_cleared_level_is_the_goal_and_a_game_over_is_not():
    par = pacman_parallel_v0.parallel_env()
    assert par.metadata["episode_scoring"] == GAME_SCORE
    m = maze()
    par.reset(seed=0)
    # One node right of the top-left pill, the only pill left: LEFT clears the level.
    par.game.pills[0, :-1] = False
    par.game.pills[0, 0] = True
    par.game.pills_left[0] = 1
    par.game.pacman[0] = m.neighbour[m.pill_nodes[0], RIGHT]
    _, _, terminations, _, infos = par.step({PACMAN: LEFT})
    assert all(terminations.values()) and all(info["goal_reached"] for info in infos.values())
    par.reset(seed=0)
    par.game.lives[0] = 0  # the next collision ends the game
    rng = np.random.default_rng(0)
    while par.agents:
        _, _, terminations, _, infos = par.step({PACMAN: int(rng.integers(5))})
    assert terminations[PACMAN] and par.game.game_over[0]
    assert not any(info["goal_reached"] for info in infos.values())
