"""The four reference Ms. Pac-Man controllers (the leaderboard's reference rows).

Each is batched: ``controller.act(state)`` maps a
:class:`~pb_envs.pacman.engine.GameState` of ``n`` games (``env.unwrapped.game`` of the
single env, ``env.game`` of the vector env) to ``(n,)`` moves in 0..4. The random ones
draw from the generator they are given, so a rollout replays from its seeds.

- :class:`RandomController`: uniform over the five moves every tick (the spec's
  reference row, about 500 points in the original simulator).
- :class:`RandomNoReverseController`: uniform over the legal moves that do not reverse
  her direction, every tick (so she only turns at junctions and corners).
- :class:`GreedyPillController`: the shortest path to the nearest pill or power pill,
  ghosts ignored (the simulator's ``NearestPillPacMan``: about 2,750 points, level
  cleared about 85% of the time). Ties go to the pill listed first and to the first
  move in the order UP, RIGHT, DOWN, LEFT, as in the simulator.
- :class:`StarterController`: the rule-based starter player after the simulator's
  ``StarterPacMan``: if a non-edible ghost outside the lair is closer than
  ``flee_distance`` (20), take the move that maximises the distance to the nearest
  such ghost; else, if an edible ghost is within ``chase_distance`` (the simulator has
  no limit; default 60), move towards the nearest one; else go to the nearest pill.

:func:`play_games` plays a batch of first-level games to their ends with a controller
(the reference-score benchmark and tests use it).
"""

from __future__ import annotations

import numpy as np

from pb_envs.pacman.engine import GameState
from pb_envs.pacman.env import play
from pb_envs.pacman.ghosts import GhostController, random_ghosts
from pb_envs.pacman.maze import FAR, maze
from pb_envs.pacman.tables import tables


def _moves_towards(state: GameState, targets: np.ndarray, away: bool = False) -> np.ndarray:
    """The first move of a shortest path to ``targets`` (or the move farthest from them)."""
    m = maze()
    neighbours = m.neighbour[state.pacman, :4]
    distances = m.distance[np.where(neighbours >= 0, neighbours, m.lair), targets[:, None]]
    if away:
        return np.where(neighbours >= 0, distances, -1).argmax(axis=1)
    return np.where(neighbours >= 0, distances, FAR + 1).argmin(axis=1)


def nearest_pill_node(state: GameState) -> np.ndarray:
    """The node of the nearest remaining pill or power pill of each game."""
    m = maze()
    distances = np.where(
        state.pills[:, :-1], m.distance[state.pacman[:, None], m.pill_nodes], FAR
    )
    return m.pill_nodes[distances.argmin(axis=1)]


class RandomController:
    """Uniform over UP, RIGHT, DOWN, LEFT, NEUTRAL every tick."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng

    def act(self, state: GameState) -> np.ndarray:
        return self.rng.integers(0, 5, size=len(state))


class RandomNoReverseController:
    """Uniform over the legal moves that do not reverse her direction, every tick."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng

    def act(self, state: GameState) -> np.ndarray:
        uniforms = self.rng.random(len(state))
        return tables().ghost_random_move(state.pacman, state.pacman_dir, uniforms)


class GreedyPillController:
    """The shortest path to the nearest pill or power pill; ghosts ignored."""

    def act(self, state: GameState) -> np.ndarray:
        return _moves_towards(state, nearest_pill_node(state))


class StarterController:
    """Flee a close non-edible ghost, else chase a close edible ghost, else eat pills."""

    def __init__(self, flee_distance: int = 20, chase_distance: int = 60):
        self.flee_distance = flee_distance
        self.chase_distance = chase_distance

    def act(self, state: GameState) -> np.ndarray:
        m = maze()
        distances = m.distance[state.pacman[:, None], state.ghosts].astype(np.int64)
        outside = state.lair == 0
        edible = state.edible > 0
        rows = np.arange(len(state))
        threat = np.where(outside & ~edible, distances, FAR)
        prey = np.where(outside & edible, distances, FAR)
        nearest_threat, nearest_prey = threat.argmin(axis=1), prey.argmin(axis=1)
        flee = threat[rows, nearest_threat] < self.flee_distance
        chase = ~flee & (prey[rows, nearest_prey] < self.chase_distance)
        moves = _moves_towards(state, nearest_pill_node(state))
        if chase.any():
            chased = _moves_towards(state, state.ghosts[rows, nearest_prey])
            moves = np.where(chase, chased, moves)
        if flee.any():
            fled = _moves_towards(state, state.ghosts[rows, nearest_threat], away=True)
            moves = np.where(flee, fled, moves)
        return moves


def play_games(
    controller, games: int, rng: np.random.Generator, ghosts: GhostController = random_ghosts
) -> GameState:
    """``games`` first-level games to their ends (cleared, game over, or 4,000 ticks),
    played at once through the envs' step function; returns the final states.

    ``controller`` is anything with ``act(state) -> moves``; the ghosts draw from ``rng``.
    """
    state = GameState(games)
    running = np.arange(games)
    while len(running):
        live = state.take(running)
        play(live, controller.act(live), rng, ghosts, "tick")
        state.put(running, live)
        running = running[~(live.terminated | live.truncated)]
    return state
