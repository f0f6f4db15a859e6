"""The reference Ms. Pac-Man controllers, and the engine's scores against the simulator's."""

import re

import gymnasium as gym
import numpy as np
import pytest

import pb_envs  # noqa: F401  (registers PacMan-PB-v0)
from pb_envs.pacman.controllers import (
    CONTROLLERS,
    GreedyPillController,
    RandomController,
    RandomNoReverseController,
    StarterController,
    play_games,
)
from pb_envs.pacman.env import PacManVectorEnv
from pb_envs.pacman.maze import DOWN, LEFT, NEUTRAL, RIGHT, UP, maze
from pb_envs.pacman.state import GameState


def node(x: int, y: int) -> int:
    return maze().node_at(x, y)


def test_greedy_heads_for_the_nearest_pill():
    s = GameState(2)
    s.pills[:, :-1] = False
    # Game 0: at (20, 4) (tile (5, 1)), the only pill on tile (1, 1): go LEFT.
    s.pacman[0] = node(20, 4)
    s.pills[0, maze().pill_at[node(4, 4)]] = True
    # Game 1: at the start, the only pill on tile (21, 26): the path starts RIGHT.
    s.pills[1, maze().pill_at[node(84, 104)]] = True
    greedy = GreedyPillController(PacManVectorEnv(2))
    np.testing.assert_array_equal(greedy.moves(s), [LEFT, RIGHT])


def test_starter_flees_a_close_ghost_and_chases_an_edible_one():
    s = GameState(3)
    s.pacman[:] = node(20, 4)
    s.lair[:, 0] = 0
    s.ghosts[:, 0] = node(12, 4)  # 8 units to her left
    s.edible[1, 0] = 100
    s.ghosts[2, 0] = node(100, 116)  # far away: eat pills
    env = PacManVectorEnv(3)
    moves = StarterController(env).moves(s)
    assert moves[0] == RIGHT  # flee the ghost: away from it along row 1
    assert moves[1] == LEFT  # chase the edible one
    assert moves[2] == GreedyPillController(env).moves(s.take([2]))[0]


def only_pill_at(s: GameState, x: int, y: int) -> None:
    s.pills[:, :-1] = False
    s.pills[:, maze().pill_at[node(x, y)]] = True
    s.pills_left[:] = 1


def out_of_lair(s: GameState, row: int, ghost: int, at: int, edible: int = 0) -> None:
    s.ghosts[row, ghost], s.lair[row, ghost], s.edible[row, ghost] = at, 0, edible


@pytest.mark.parametrize("chase_distance", [None, 10**6])
def test_starter_with_no_edible_ghost_goes_for_pills(chase_distance):
    """Her only pill is to the LEFT; a non-edible ghost far away in the bottom right is
    never chased, whatever the chase limit (the old ``FAR`` sentinel made a limit above
    it chase ghost 0), and an "edible" ghost still in the lair is not chased either."""
    s = GameState(3)
    s.pacman[:] = node(20, 4)
    only_pill_at(s, 4, 4)
    out_of_lair(s, 1, 0, node(100, 116))
    out_of_lair(s, 2, 0, node(100, 116))
    s.edible[2, 1] = 150  # Pinky edible but in the lair: rule 2 needs a ghost outside
    env = PacManVectorEnv(3)
    moves = StarterController(env, chase_distance=chase_distance).moves(s)
    np.testing.assert_array_equal(moves, [LEFT, LEFT, LEFT])
    np.testing.assert_array_equal(moves, GreedyPillController(env).moves(s))


def test_starter_flees_the_first_close_ghost_in_order_not_the_nearest():
    """Blinky 16 units away round the corner to her right, Pinky 8 to her left, both
    closer than 20: she flees Blinky (first in the order Blinky, Pinky, Inky, Sue), so
    she goes LEFT; with Blinky edible she flees Pinky and goes RIGHT; with both exactly
    20 away (not closer than 20) she goes for her pill, LEFT."""
    m = maze()
    s = GameState(3)
    here = node(20, 4)
    s.pacman[:] = here
    only_pill_at(s, 4, 4)
    for row in range(2):
        out_of_lair(s, row, 0, node(24, 16), edible=100 if row == 1 else 0)
        out_of_lair(s, row, 1, node(12, 4))
    out_of_lair(s, 2, 0, node(24, 20))
    out_of_lair(s, 2, 1, node(4, 8))
    assert (m.distance[here, node(12, 4)], m.distance[here, node(24, 16)]) == (8, 16)
    assert m.distance[here, node(24, 20)] == m.distance[here, node(4, 8)] == 20
    moves = StarterController(PacManVectorEnv(3)).moves(s)
    np.testing.assert_array_equal(moves, [LEFT, RIGHT, LEFT])


def test_starter_chases_an_edible_ghost_at_any_distance_unless_limited():
    m = maze()
    s = GameState(2)
    s.pacman[:] = node(20, 4)
    only_pill_at(s, 4, 4)
    ghost = node(100, 116)
    out_of_lair(s, 0, 0, ghost, edible=150)
    out_of_lair(s, 1, 0, ghost, edible=150)
    far = int(m.distance[node(20, 4), ghost])
    assert far > 60
    env = PacManVectorEnv(2)
    move = StarterController(env).moves(s)[0]
    # The first move of a shortest path to the ghost (not the pill's LEFT).
    assert m.distance[m.neighbour[node(20, 4), move], ghost] == far - 1 and move != LEFT
    limited = StarterController(env, chase_distance=far).moves(s)
    np.testing.assert_array_equal(limited, [LEFT, LEFT])  # not closer than the limit
    assert StarterController(env, chase_distance=far + 1).moves(s)[0] == move


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"chase_distance": 0}, "invalid chase_distance 0: expected an int >= 1"),
        ({"chase_distance": 2.5}, "invalid chase_distance 2.5"),
        ({"chase_distance": True}, "invalid chase_distance True"),
        ({"flee_distance": -3}, "invalid flee_distance -3"),
        ({"flee_distance": None}, "invalid flee_distance None"),
    ],
)
def test_starter_options_are_validated(kwargs, message):
    with pytest.raises(ValueError, match=f"^{re.escape(message)}"):
        StarterController(PacManVectorEnv(1), **kwargs)


def test_random_controllers_are_seeded_and_legal():
    s = GameState(500)
    env = PacManVectorEnv(500)
    moves = RandomController(env, seed=0).moves(s)
    assert set(moves.tolist()) == {UP, RIGHT, DOWN, LEFT, NEUTRAL}
    np.testing.assert_array_equal(moves, RandomController(env, seed=0).moves(s))
    assert not np.array_equal(moves, RandomController(env, seed=1).moves(s))
    # At the start she faces LEFT in a corridor: without reversing, LEFT is all that is left.
    assert (RandomNoReverseController(env, seed=0).moves(s) == LEFT).all()


def test_every_controller_acts_on_the_env_it_was_built_for():
    """``act`` reads the game of the env (under gym.make's wrappers too), one move per
    row of the observation batch, and agrees with ``moves`` on that game."""
    assert list(CONTROLLERS) == ["random", "random-no-reverse", "greedy", "starter"]
    single = gym.make("PacMan-PB-v0")
    vector = gym.make_vec("PacMan-PB-v0", num_envs=4)
    for name, controller_class in CONTROLLERS.items():
        obs, _ = single.reset(seed=3)
        one = controller_class(single, seed=7)
        for _ in range(50):
            action = one.act(obs[None])
            assert action.shape == (1,) and single.action_space.contains(int(action[0]))
            obs, *_ = single.step(int(action[0]))
        obs, _ = vector.reset(seed=3)
        batch, twin = controller_class(vector, seed=7), controller_class(vector, seed=7)
        for _ in range(50):
            actions = batch.act(obs, deterministic=True)
            assert actions.shape == (4,) and vector.action_space.contains(actions), name
            np.testing.assert_array_equal(actions, twin.moves(vector.unwrapped.game))
            obs, *_ = vector.step(actions)


def test_controller_misuse_is_a_clear_error():
    with pytest.raises(ValueError, match=r"^invalid env .*: expected a Ms\. Pac-Man env"):
        GreedyPillController(gym.make("CartPole-v1"))
    env = gym.make("PacMan-PB-v0")
    greedy = GreedyPillController(env)
    with pytest.raises(RuntimeError, match=r"^call reset\(\) on the env before act\(\)"):
        greedy.act(np.zeros((1, 25), dtype=np.float32))
    obs, _ = env.reset(seed=0)
    message = r"^invalid observations of 25 rows: expected a batch of the env's 1 games$"
    with pytest.raises(ValueError, match=message):
        greedy.act(obs)  # one observation, not a batch of one


@pytest.mark.slow
def test_reference_scores_match_the_simulator():
    """1,000 games each, as the spec's table: about 500 for random moves, about 2,750
    and about 85% cleared for the greedy pill eater. The bounds are 5 standard errors
    around those figures (sd about 200 and 450) and 5 points of clearing share."""
    env = PacManVectorEnv(1000)
    random_scores = play_games(
        RandomController(env, seed=10), 1000, np.random.default_rng(11)
    ).score
    assert abs(random_scores.mean() - 500) < 5 * 200 / np.sqrt(1000)
    greedy = play_games(GreedyPillController(env), 1000, np.random.default_rng(12))
    assert abs(greedy.score.mean() - 2750) < 5 * 450 / np.sqrt(1000)
    assert abs(np.mean(greedy.pills_left == 0) - 0.85) < 0.05
    starter = play_games(StarterController(env), 300, np.random.default_rng(13))
    assert starter.score.mean() > greedy.score.mean() + 1000
