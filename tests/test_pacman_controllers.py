"""The reference Ms. Pac-Man controllers, and the engine's scores against the simulator's."""

import numpy as np
import pytest

from pb_envs.pacman.controllers import (
    GreedyPillController,
    RandomController,
    RandomNoReverseController,
    StarterController,
    play_games,
)
from pb_envs.pacman.engine import GameState
from pb_envs.pacman.maze import DOWN, LEFT, NEUTRAL, RIGHT, UP, maze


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
    np.testing.assert_array_equal(GreedyPillController().act(s), [LEFT, RIGHT])


def test_starter_flees_a_close_ghost_and_chases_an_edible_one():
    s = GameState(3)
    s.pacman[:] = node(20, 4)
    s.lair[:, 0] = 0
    s.ghosts[:, 0] = node(12, 4)  # 8 units to her left
    s.edible[1, 0] = 100
    s.ghosts[2, 0] = node(100, 116)  # far away: eat pills
    moves = StarterController().act(s)
    assert moves[0] == RIGHT  # flee the ghost: away from it along row 1
    assert moves[1] == LEFT  # chase the edible one
    assert moves[2] == GreedyPillController().act(s.take([2]))[0]


def test_random_controllers_are_seeded_and_legal():
    s = GameState(500)
    moves = RandomController(np.random.default_rng(0)).act(s)
    assert set(moves.tolist()) == {UP, RIGHT, DOWN, LEFT, NEUTRAL}
    np.testing.assert_array_equal(moves, RandomController(np.random.default_rng(0)).act(s))
    # At the start she faces LEFT in a corridor: without reversing, LEFT is all that is left.
    assert (RandomNoReverseController(np.random.default_rng(0)).act(s) == LEFT).all()


@pytest.mark.slow
def test_reference_scores_match_the_simulator():
    """1,000 games each, as the spec's table: about 500 for random moves, about 2,750
    and about 85% cleared for the greedy pill eater. The bounds are 5 standard errors
    around those figures (sd about 200 and 450) and 5 points of clearing share."""
    random_scores = play_games(
        RandomController(np.random.default_rng(10)), 1000, np.random.default_rng(11)
    ).score
    assert abs(random_scores.mean() - 500) < 5 * 200 / np.sqrt(1000)
    greedy = play_games(GreedyPillController(), 1000, np.random.default_rng(12))
    assert abs(greedy.score.mean() - 2750) < 5 * 450 / np.sqrt(1000)
    assert abs(np.mean(greedy.pills_left == 0) - 0.85) < 0.05
    starter = play_games(StarterController(), 300, np.random.default_rng(13))
    assert starter.score.mean() > greedy.score.mean() + 1000
