"""The tick of the batched Ms. Pac-Man game.

Spec: ``shared/specs/pacman.md``, "One tick, in order". A
:class:`~pb_envs.pacman.state.GameState` holds ``n`` games as numpy arrays;
:func:`advance` runs one tick of every game with a few fancy-index operations over the
batch (no loop over games), so the single env (a batch of one) and every row of the
vector env follow the same code.

Randomness. Each tick of each game consumes exactly one row of
``UNIFORMS_PER_TICK`` = 9 draws from U[0, 1), taken in one call from the env's seeded
generator: column 0 decides the global reversal (< 0.0015), columns 1-4 go to the
ghost controller (one per ghost), columns 5-8 pick the random fall-back move of each
ghost. A game therefore replays bit for bit from (seed, actions), whatever the
controller does.

Where the spec leaves a case open, the engine follows the simulator (v6.2):

- Ms. Pac-Man standing still (no legal request, no legal last direction) forgets her
  direction: it becomes NEUTRAL, and NEUTRAL then keeps her still until she requests a
  legal move.
- A reversal "happens" in a game when the power pill or the 0.0015 draw triggers it
  and at least one ghost outside the lair has a direction to reverse. A ghost still
  on the exit node, which has not moved since leaving the lair, has none: on a
  reversal tick it stays put. If no ghost can reverse, the ghosts make their normal
  moves.
- An edible ghost reverses on a reversal tick whatever its speed.
- Ghosts decide (ask their controller) on junctions and on the exit node before their
  first move, and only on ticks where they may move.
"""

from __future__ import annotations

import functools

import numpy as np

from pb_envs.pacman.ghosts import GhostController
from pb_envs.pacman.maze import LEFT, NEUTRAL, OPPOSITE, maze
from pb_envs.pacman.state import (
    EAT_DISTANCE,
    EATEN_LAIR_TIME,
    EDIBLE_TIME,
    EXTRA_LIFE_SCORE,
    GHOST_SCORE,
    INITIAL_LAIR_TIMES,
    N_GHOSTS,
    PILL_SCORE,
    POWER_PILL_SCORE,
    REVERSAL_PROBABILITY,
    GameState,
)
from pb_envs.pacman.tables import tables

UNIFORMS_PER_TICK = 9


def _restart_positions(s: GameState, rows: np.ndarray) -> None:
    """After a lost life: everyone back to the start, the multiplier back to 1."""
    m = maze()
    s.pacman[rows] = m.pacman_start
    s.pacman_dir[rows] = LEFT
    s.ghosts[rows] = m.lair
    s.ghost_dirs[rows] = NEUTRAL
    s.edible[rows] = 0
    s.lair[rows] = INITIAL_LAIR_TIMES
    s.multiplier[rows] = 1


PILL_VALUE = np.append(np.where(maze().is_power, POWER_PILL_SCORE, PILL_SCORE), 0)
IS_POWER = np.append(maze().is_power, False)
GHOST_ORDER = np.arange(N_GHOSTS)
MAY_MOVE = np.arange(EDIBLE_TIME + 1) % 2 == 1
MAY_MOVE[0] = True
"""Indexed by a ghost's edible time: may it move this tick (half speed when edible)."""


def ghosts_may_move(s: GameState) -> np.ndarray:
    """``(n, 4)`` bool: the ghosts that move this tick unless a reversal decides for them:
    outside the lair and, when edible, only while their remaining edible time is odd
    (half speed). The tick and the ghost agents' "decides next" both ask this."""
    return (s.lair == 0) & MAY_MOVE[s.edible]


def advance(
    s: GameState,
    actions: np.ndarray,
    uniforms: np.ndarray,
    ghost_controller: GhostController,
) -> tuple[np.ndarray, np.ndarray]:
    """One tick of every game in ``s`` (in place), in the spec's order.

    Args:
        s: the games; every one must still be running.
        actions: ``(n,)`` Ms. Pac-Man's requested moves in 0..4.
        uniforms: ``(n, UNIFORMS_PER_TICK)`` U[0, 1) draws (see the module docstring).
        ghost_controller: see :mod:`pb_envs.pacman.ghosts`.

    Returns:
        ``(rewards, life_lost)``: the score change and whether a life was lost, ``(n,)``.

    Rare cases (a power pill, a reversal, a collision) are skipped when no game has
    them; ``np.count_nonzero`` is the truth test because on small batches it costs a
    third of ``ndarray.any``, and the single env is a batch of one.
    """
    m, t = maze(), tables()
    n = len(s)
    rows = _rows(n)

    # 1. Ms. Pac-Man moves.
    move = t.pacman_move[s.pacman, s.pacman_dir, actions]
    s.pacman = m.neighbour[s.pacman, move]
    s.pacman_dir = move

    # 2. Pills and power pills (the dummy last column stands for "no pill here").
    pill = m.pill_at[s.pacman]
    eaten = s.pills[rows, pill]
    s.pills[rows, pill] = False
    s.pills_left -= eaten
    rewards = PILL_VALUE[pill] * eaten
    power = eaten & IS_POWER[pill]
    outside = s.lair == 0
    if np.count_nonzero(power):
        s.multiplier[power] = 1
        s.edible[power] = np.where(outside[power], EDIBLE_TIME, 0)

    # 3. Ghosts: a global reversal, or their normal moves.
    movable = ghosts_may_move(s)
    trigger = power | (uniforms[:, 0] < REVERSAL_PROBABILITY)
    reversing = None
    if np.count_nonzero(trigger):
        reversing = trigger[:, None] & outside & (s.ghost_dirs != NEUTRAL)
        movable &= ~reversing.any(axis=1)[:, None]
    new_dirs = s.ghost_dirs
    if np.count_nonzero(movable):
        choice = s.ghost_dirs
        deciding = movable & t.decides[s.ghosts, s.ghost_dirs]
        if np.count_nonzero(deciding):
            asked = ghost_controller(s, deciding, uniforms[:, 1:5])
            choice = np.where(deciding, asked, s.ghost_dirs)
        resolved = t.ghost_resolve[s.ghosts, s.ghost_dirs, choice]
        fall_back = resolved < 0
        if np.count_nonzero(fall_back):
            random_move = t.ghost_random_move(s.ghosts, s.ghost_dirs, uniforms[:, 5:9])
            resolved = np.where(fall_back, random_move, resolved)
        new_dirs = np.where(movable, resolved, s.ghost_dirs)
    moving = movable
    if reversing is not None:
        new_dirs = np.where(reversing, OPPOSITE[s.ghost_dirs], new_dirs)
        moving = movable | reversing
    s.ghosts = np.where(moving, m.neighbour[s.ghosts, new_dirs], s.ghosts)
    s.ghost_dirs = new_dirs

    # 4. Collisions, in ghost order; a lost life ends the checks of that game.
    hit = _within_eat_distance()[s.pacman[:, None], s.ghosts]
    life_lost = _no_lives_lost(n)
    if np.count_nonzero(hit):
        is_edible = s.edible > 0
        killer = hit & ~is_edible
        life_lost = killer.any(axis=1)
        first_killer = np.where(life_lost, killer.argmax(axis=1), N_GHOSTS)
        eat = hit & is_edible & (first_killer[:, None] > GHOST_ORDER)
        if np.count_nonzero(eat):
            doubling = np.left_shift(1, np.cumsum(eat, axis=1)) // 2
            rewards = rewards + (GHOST_SCORE * s.multiplier[:, None] * doubling * eat).sum(axis=1)
            s.multiplier = s.multiplier * 2 ** eat.sum(axis=1)
            s.ghosts[eat] = m.lair
            s.ghost_dirs[eat] = NEUTRAL
            s.edible[eat] = 0
            s.lair[eat] = EATEN_LAIR_TIME
        if np.count_nonzero(life_lost):
            s.lives -= life_lost
            over = life_lost & (s.lives <= 0)
            s.game_over |= over
            _restart_positions(s, life_lost & ~over)
        else:
            life_lost = _no_lives_lost(n)

    # 5. Timers. The edible countdown is skipped in a game that lost a life this tick;
    # the lair timers count down in every game, in one that lost a life from the
    # initial lair times just set (spec step 4, as the simulator does), so that after a
    # death Blinky is on the exit node 39 ticks later.
    counting = s.edible > 0
    if life_lost is not _no_lives_lost(n):
        counting &= ~life_lost[:, None]
    in_lair = s.lair > 0
    s.edible -= counting
    s.lair -= in_lair
    leaving = in_lair & (s.lair == 0)
    if np.count_nonzero(leaving):
        s.ghosts[leaving] = m.ghost_exit

    # 6. The extra life, then the clock.
    s.score += rewards
    extra = (s.score >= EXTRA_LIFE_SCORE) & ~s.extra_life_given
    if np.count_nonzero(extra):
        extra &= ~s.game_over
        s.lives += extra
        s.extra_life_given |= extra
    s.level_tick += 1
    return rewards, life_lost.copy()


@functools.cache
def _within_eat_distance() -> np.ndarray:
    """``(nodes + 1, nodes + 1)`` bool: the collision test of step 4 as one lookup."""
    near = maze().distance <= EAT_DISTANCE
    near.flags.writeable = False
    return near


@functools.cache
def _rows(n: int) -> np.ndarray:
    return np.arange(n)


@functools.cache
def _no_lives_lost(n: int) -> np.ndarray:
    """A shared all-False ``(n,)`` array (read-only), the common case of step 4."""
    none = np.zeros(n, dtype=np.bool_)
    none.flags.writeable = False
    return none


def draw_uniforms(rng: np.random.Generator, n: int) -> np.ndarray:
    """The random draws of one tick of ``n`` games, in the order the engine uses them."""
    return rng.random((n, UNIFORMS_PER_TICK))
