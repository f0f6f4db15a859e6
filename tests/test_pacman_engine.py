"""The tick of the batched engine against the rules of shared/specs/pacman.md."""

import numpy as np
import pytest

from pb_envs.pacman.engine import advance
from pb_envs.pacman.ghosts import random_ghosts
from pb_envs.pacman.maze import DOWN, LEFT, NEUTRAL, RIGHT, UP, maze
from pb_envs.pacman.state import EDIBLE_TIME, INITIAL_LAIR_TIMES, GameState

QUIET = 0.5  # a uniform draw that triggers no global reversal


def node(x: int, y: int) -> int:
    return maze().node_at(x, y)


def game(**fields) -> GameState:
    """One game; ghosts not mentioned stay in the lair far longer than any test."""
    s = GameState(1)
    s.lair[:] = 10_000
    for name, value in fields.items():
        getattr(s, name)[:] = value
    return s


def place_ghost(s: GameState, ghost: int, at: int, direction: int, edible: int = 0) -> None:
    s.ghosts[0, ghost], s.ghost_dirs[0, ghost] = at, direction
    s.lair[0, ghost], s.edible[0, ghost] = 0, edible


def choosing(moves):
    """A ghost controller that always asks for ``moves`` (one per ghost)."""
    return lambda state, deciding, uniforms: np.tile(np.array(moves), (len(state), 1))


def tick(s, action=NEUTRAL, controller=random_ghosts, reversal=QUIET, choice=QUIET, fall=QUIET):
    uniforms = np.array([[reversal] + [choice] * 4 + [fall] * 4])
    rewards, life_lost = advance(s, np.array([action]), uniforms, controller)
    return int(rewards[0]), bool(life_lost[0])


def eat_pill(s: GameState, at: int) -> None:
    s.pills[0, maze().pill_at[at]] = False
    s.pills_left -= 1


def pill_index(x: int, y: int) -> int:
    return int(maze().pill_at[node(x, y)])


def test_pacman_takes_request_else_last_direction_else_stands_still():
    s = game(pacman=node(8, 4), pacman_dir=RIGHT)
    tick(s, UP)  # UP is a wall: keeps going RIGHT
    assert s.pacman[0] == node(9, 4) and s.pacman_dir[0] == RIGHT
    tick(s, LEFT)  # reversing is always allowed
    assert s.pacman[0] == node(8, 4) and s.pacman_dir[0] == LEFT
    s = game(pacman=node(4, 4), pacman_dir=LEFT)  # top-left corner
    tick(s, UP)
    assert s.pacman[0] == node(4, 4) and s.pacman_dir[0] == NEUTRAL
    tick(s, NEUTRAL)  # standing still, NEUTRAL keeps her still
    assert s.pacman[0] == node(4, 4)


def test_pill_and_power_pill_scores():
    s = game(pacman=node(7, 4), pacman_dir=RIGHT)
    reward, _ = tick(s)
    assert reward == 10 and s.score[0] == 10 and s.pills_left[0] == 223
    assert not s.pills[0, pill_index(8, 4)]
    for _ in range(3):
        assert tick(s)[0] == 0  # the nodes between tile centres hold no pill
    assert tick(s)[0] == 10
    s = game(pacman=node(4, 7), pacman_dir=DOWN, multiplier=8)
    assert tick(s)[0] == 50 and s.multiplier[0] == 1
    assert not s.pills[0, pill_index(4, 8)]
    # Walking back over eaten pills scores nothing.
    tick(s, UP)
    assert tick(s, DOWN)[0] == 0


def test_power_pill_makes_ghosts_outside_edible_for_200_ticks():
    s = game(pacman=node(4, 7), pacman_dir=DOWN)
    place_ghost(s, 0, node(60, 16), RIGHT)
    s.lair[0, 1] = 5
    tick(s)
    # Set to 200, then counted down once at the end of the tick.
    assert s.edible[0, 0] == EDIBLE_TIME - 1
    assert s.edible[0, 1] == 0


def test_ghost_scores_double_per_ghost_and_reset_on_power_pill():
    start = node(60, 4)
    s = game(pacman=start, pacman_dir=RIGHT)
    eat_pill(s, node(64, 4))
    for ghost in range(4):
        # Even edible time: the ghosts do not move this tick.
        place_ghost(s, ghost, node(62, 4), RIGHT, edible=10)
    reward, lost = tick(s)
    assert not lost
    assert reward == 200 + 400 + 800 + 1600
    assert s.multiplier[0] == 16
    assert (s.ghosts[0] == maze().lair).all() and (s.edible[0] == 0).all()
    # One ghost per tick: 200 then 400, and a power pill takes the multiplier back to 1.
    s = game(pacman=node(8, 4), pacman_dir=RIGHT)
    place_ghost(s, 0, node(11, 4), LEFT, edible=10)
    place_ghost(s, 1, node(16, 4), LEFT, edible=10)
    assert tick(s)[0] == 200 + 0
    tick(s)
    tick(s)
    reward, _ = tick(s)  # at (12, 4), a pill tile: 10 + the second ghost
    assert reward == 10 + 400
    s.pacman[0], s.pacman_dir[0] = node(4, 7), DOWN
    place_ghost(s, 2, node(4, 10), UP, edible=0)
    reward, _ = tick(s)  # power pill at (4, 8), ghost reversed to (4, 11): distance 3
    assert reward == 50 and s.multiplier[0] == 1
    tick(s, UP)
    place_ghost(s, 3, node(4, 5), DOWN, edible=10)
    assert tick(s, UP)[0] == 200


def test_pill_on_the_node_where_she_dies_still_scores():
    s = game(pacman=node(7, 4), pacman_dir=RIGHT)
    place_ghost(s, 0, node(11, 4), LEFT)
    reward, lost = tick(s)
    assert lost and reward == 10 and s.score[0] == 10
    assert not s.pills[0, pill_index(8, 4)] and s.pills_left[0] == 223


def test_power_pill_and_ghost_contact_in_the_same_tick_eats_the_ghost():
    s = game(pacman=node(4, 7), pacman_dir=DOWN)
    place_ghost(s, 0, node(4, 11), UP)  # reverses to (4, 12): distance 4
    place_ghost(s, 1, node(4, 9), DOWN)  # reverses to (4, 10): distance 2
    reward, lost = tick(s)
    assert not lost
    assert reward == 50 + 200
    assert s.ghosts[0, 1] == maze().lair and s.ghosts[0, 0] == node(4, 12)


def test_power_pill_reverses_every_ghost_outside_the_lair():
    s = game(pacman=node(4, 7), pacman_dir=DOWN)
    place_ghost(s, 0, node(60, 16), RIGHT)
    place_ghost(s, 1, node(12, 30), DOWN)
    place_ghost(s, 2, maze().ghost_exit, NEUTRAL)  # not moved yet: nothing to reverse
    tick(s, controller=choosing([DOWN, DOWN, LEFT, DOWN]))
    assert s.ghosts[0, 0] == node(59, 16) and s.ghost_dirs[0, 0] == LEFT
    assert s.ghosts[0, 1] == node(12, 29) and s.ghost_dirs[0, 1] == UP
    assert s.ghosts[0, 2] == maze().ghost_exit


def test_global_reversal_draw():
    s = game(pacman=node(4, 116), pacman_dir=LEFT)
    place_ghost(s, 0, node(60, 16), RIGHT)
    place_ghost(s, 1, node(62, 16), RIGHT, edible=10)  # edible, even: reverses anyway
    tick(s, reversal=0.0014)
    assert s.ghosts[0, 0] == node(59, 16) and s.ghosts[0, 1] == node(61, 16)
    tick(s, reversal=0.0015)  # not below 0.0015: normal moves
    assert s.ghosts[0, 0] == node(58, 16) and s.ghost_dirs[0, 0] == LEFT


def test_edible_ghosts_move_only_on_odd_edible_time():
    s = game(pacman=node(4, 116), pacman_dir=LEFT)
    place_ghost(s, 0, node(62, 16), RIGHT, edible=11)
    place_ghost(s, 1, node(62, 4), RIGHT)
    positions = []
    for _ in range(4):
        tick(s)
        positions.append(int(s.ghosts[0, 0]))
    # edible 11 (moves), 10 (stays), 9 (moves), 8 (stays)
    assert positions == [node(63, 16), node(63, 16), node(64, 16), node(64, 16)]
    assert s.ghosts[0, 1] == node(66, 4)  # a non-edible ghost moves every tick


def test_random_ghosts_go_straight_more_often():
    def straight_share(at, direction):
        share = {}
        for choice in range(5):
            for fall in (0.25, 0.75):
                s = game(pacman=node(4, 116), pacman_dir=LEFT)
                place_ghost(s, 0, at, direction)
                tick(s, choice=(choice + 0.5) / 5, fall=fall)
                share[int(s.ghost_dirs[0, 0])] = share.get(int(s.ghost_dirs[0, 0]), 0) + 0.1
        return {move: round(p, 6) for move, p in share.items()}

    # Four-way junction (24, 16) entered moving RIGHT: straight 3/5.
    assert straight_share(node(24, 16), RIGHT) == {UP: 0.2, RIGHT: 0.6, DOWN: 0.2}
    # Three-way junction (12, 16) (no UP) entered along the corridor: straight 4/5.
    assert straight_share(node(12, 16), RIGHT) == {RIGHT: 0.8, DOWN: 0.2}
    # The same T entered from its stem (moving UP): 1/2 each way.
    assert straight_share(node(12, 16), UP) == {RIGHT: 0.5, LEFT: 0.5}
    # Leaving the lair: 1/2 each way.
    assert straight_share(maze().ghost_exit, NEUTRAL) == {RIGHT: 0.5, LEFT: 0.5}


def test_ghosts_never_reverse_on_their_own_and_follow_corners():
    s = game(pacman=node(4, 116), pacman_dir=LEFT)
    place_ghost(s, 0, node(5, 4), LEFT)  # heading into the top-left corner
    tick(s, controller=choosing([RIGHT, RIGHT, RIGHT, RIGHT]))  # a reversal: refused
    assert s.ghosts[0, 0] == node(4, 4)
    tick(s, controller=choosing([RIGHT, RIGHT, RIGHT, RIGHT]))  # not a junction: not asked
    assert s.ghosts[0, 0] == node(4, 5) and s.ghost_dirs[0, 0] == DOWN


def release_ticks(s: GameState, ticks: int = 100) -> dict[int, int]:
    """Run ``ticks`` NEUTRAL ticks without a lost life; the tick (1, 2, ...) on which each
    ghost is first out of the lair, always on the exit node."""
    released = {}
    for t in range(1, ticks + 1):
        _, lost = tick(s, NEUTRAL)
        assert not lost
        for ghost in range(4):
            if ghost not in released and s.ghosts[0, ghost] != maze().lair:
                released[ghost] = t
                assert s.ghosts[0, ghost] == maze().ghost_exit
    return released


def test_lair_timers_release_ghosts_in_order():
    # Blinky first leaves after 40 ticks, then 60, 80, 100.
    assert release_ticks(GameState(1)) == dict(enumerate(INITIAL_LAIR_TIMES))


def test_eaten_ghost_returns_after_40_ticks():
    s = game(pacman=node(60, 4), pacman_dir=RIGHT)
    eat_pill(s, node(64, 4))
    place_ghost(s, 0, node(62, 4), RIGHT, edible=10)
    tick(s)
    assert s.ghosts[0, 0] == maze().lair and s.lair[0, 0] == 39
    s.pacman[0] = node(4, 116)
    for _ in range(38):
        tick(s)
    assert s.ghosts[0, 0] == maze().lair
    tick(s)
    assert s.ghosts[0, 0] == maze().ghost_exit and s.edible[0, 0] == 0


def test_lost_life_resets_positions_not_pills_or_clock():
    s = game(pacman=node(7, 4), pacman_dir=RIGHT, level_tick=123, multiplier=4)
    eat_pill(s, node(40, 116))
    place_ghost(s, 0, node(11, 4), LEFT)
    place_ghost(s, 1, node(60, 16), RIGHT, edible=7)
    _, lost = tick(s)
    m = maze()
    assert lost and s.lives[0] == 2 and not s.game_over[0]
    assert s.pacman[0] == m.pacman_start and s.pacman_dir[0] == LEFT
    assert (s.ghosts[0] == m.lair).all() and (s.ghost_dirs[0] == NEUTRAL).all()
    # Spec step 4: the lair timers restart from the initial lair times and still count
    # down on this tick; the edible countdown is skipped (and every ghost is inedible).
    assert tuple(s.lair[0]) == tuple(t - 1 for t in INITIAL_LAIR_TIMES)
    assert (s.edible[0] == 0).all()
    assert s.multiplier[0] == 1
    assert s.pills_left[0] == 222 and not s.pills[0, pill_index(40, 116)]
    assert s.level_tick[0] == 124


def test_after_a_death_the_ghosts_leave_the_lair_on_the_spec_s_ticks():
    """The replay consequence of spec step 4. On the death tick D the lair timers are set
    to 40, 60, 80, 100 and count down once (to 39, ...); each later tick counts down once
    more, and a ghost whose timer reaches 0 on tick D + k is on the exit node at the end
    of that tick: 40 - 1 - k = 0, so k = 39, 59, 79, 99 (one tick earlier than from the
    start of a game, whose first tick counts 40 down to 39: released on ticks 40...100)."""
    s = game(pacman=node(7, 4), pacman_dir=RIGHT, level_tick=500)
    place_ghost(s, 0, node(11, 4), LEFT)
    _, lost = tick(s)
    assert lost
    assert release_ticks(s) == {ghost: t - 1 for ghost, t in enumerate(INITIAL_LAIR_TIMES)}


def test_collision_order_eats_edible_ghosts_before_a_killer():
    s = game(pacman=node(60, 4), pacman_dir=RIGHT)
    eat_pill(s, node(64, 4))
    place_ghost(s, 0, node(62, 4), RIGHT, edible=10)
    place_ghost(s, 1, node(63, 4), LEFT)  # moves to (62, 4): kills her
    place_ghost(s, 2, node(61, 4), RIGHT, edible=10)  # after the killer: not checked
    reward, lost = tick(s)
    assert lost and reward == 200


def test_extra_life_once_at_10000():
    s = game(pacman=node(7, 4), pacman_dir=RIGHT, score=9_990)
    tick(s)
    assert s.score[0] == 10_000 and s.lives[0] == 4 and s.extra_life_given[0]
    for _ in range(4):
        tick(s)
    assert s.score[0] == 10_010 and s.lives[0] == 4


def test_level_cleared_and_game_over_terminate():
    s = game(pacman=node(7, 4), pacman_dir=RIGHT)
    s.pills[0, :-1] = False
    s.pills[0, pill_index(8, 4)] = True
    s.pills_left[0] = 1
    assert not s.terminated[0]
    tick(s)
    assert s.pills_left[0] == 0 and s.terminated[0] and not s.game_over[0]
    s = game(pacman=node(7, 4), pacman_dir=RIGHT, lives=1)
    place_ghost(s, 0, node(11, 4), LEFT)
    _, lost = tick(s)
    assert lost and s.lives[0] == 0 and s.game_over[0] and s.terminated[0]


def test_truncation_at_4000_level_ticks():
    s = game(pacman=node(4, 116), pacman_dir=LEFT, level_tick=3_998)
    tick(s)
    assert not s.truncated[0]
    tick(s)
    assert s.truncated[0] and not s.terminated[0]


@pytest.mark.parametrize("n", [1, 7])
def test_batched_rows_are_independent_of_the_batch(n):
    """Row 0 of a batch equals the same game alone, given its row of draws."""
    rng = np.random.default_rng(3)
    draws = rng.random((300, n, 9))
    actions = rng.integers(0, 5, size=(300, n))
    alone, batch = GameState(1), GameState(n)
    for t in range(300):
        advance(alone, actions[t, :1], draws[t, :1], random_ghosts)
        advance(batch, actions[t], draws[t], random_ghosts)
        for name in GameState.FIELDS:
            np.testing.assert_array_equal(getattr(alone, name)[0], getattr(batch, name)[0])


def test_copy_is_independent_of_the_original():
    s = GameState(3)
    for _ in range(60):
        advance(s, np.full(3, LEFT), np.full((3, 9), QUIET), random_ghosts)
    before = {name: getattr(s, name).copy() for name in GameState.FIELDS}
    twin = s.copy()
    for name in GameState.FIELDS:
        assert not np.shares_memory(getattr(twin, name), getattr(s, name)), name
    advance(twin, np.full(3, RIGHT), np.full((3, 9), QUIET), random_ghosts)
    twin.pills[:] = False
    twin.ghosts[:] = 0
    for name in GameState.FIELDS:
        np.testing.assert_array_equal(getattr(s, name), before[name])
    assert (twin.level_tick == 61).all() and (s.level_tick == 60).all()
