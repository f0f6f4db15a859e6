"""Lookup tables that turn the movement rules into single numpy gathers over a batch.

Built once from :func:`pb_envs.pacman.maze.maze`. Every table is indexed by
``(node, last direction, ...)`` with the lair node and NEUTRAL included, so the engine
never branches per game: a tick is a handful of fancy-index operations.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from pb_envs.pacman.maze import NEUTRAL, OPPOSITE, Maze, maze


@dataclass(frozen=True)
class MoveTables:
    """Attributes:
    pacman_move: ``(nodes + 1, 5, 5)`` int8, Ms. Pac-Man's move from (node, last
        direction, requested move): the request if legal, else the last direction if
        legal, else NEUTRAL (spec step 1).
    allowed: ``(nodes + 1, 5, 5)`` bool, (node, ghost's last direction, move): legal and
        not a reversal (any legal move when the last direction is NEUTRAL).
    ghost_resolve: ``(nodes + 1, 5, 5)`` int8, (node, last direction, controller's
        choice): the choice if allowed, else the last direction if allowed, else -1 for
        "uniformly random allowed move" (spec step 3).
    options, option_count: ``(nodes + 1, 5, 4)`` and ``(nodes + 1, 5)``, the allowed
        moves of (node, last direction) in direction order, padded with the first; the
        lair has the single option NEUTRAL. ``options[node, last, 0]`` is the way on
        along a corridor.
    decides: ``(nodes + 1, 5)`` bool, (node, ghost's last direction): does a ghost ask
        its controller there (a junction, or the exit node before its first move).

    The move tables are int64, the dtype of the engine's direction arrays, so that a
    looked-up move is stored without a conversion.
    """

    maze: Maze
    pacman_move: np.ndarray
    allowed: np.ndarray
    ghost_resolve: np.ndarray
    options: np.ndarray
    option_count: np.ndarray
    decides: np.ndarray

    def ghost_random_move(
        self, nodes: np.ndarray, last: np.ndarray, uniforms: np.ndarray
    ) -> np.ndarray:
        """A uniformly random allowed move per ghost, from one U[0, 1) draw each."""
        pick = (uniforms * self.option_count[nodes, last]).astype(np.int64)
        return self.options[nodes, last, pick]


@functools.cache
def tables() -> MoveTables:
    """The tables of Maze A, built on first use."""
    m = maze()
    n = m.n_nodes + 1
    legal = np.zeros((n, 5), dtype=np.bool_)
    legal[:, :4] = m.neighbour[:, :4] >= 0

    pacman_move = np.full((n, 5, 5), NEUTRAL, dtype=np.int64)
    allowed = np.zeros((n, 5, 5), dtype=np.bool_)
    ghost_resolve = np.full((n, 5, 5), -1, dtype=np.int64)
    options = np.full((n, 5, 4), NEUTRAL, dtype=np.int64)
    option_count = np.ones((n, 5), dtype=np.int64)
    for last in range(5):
        keep = legal[:, last]
        for request in range(5):
            pacman_move[:, last, request] = np.where(
                legal[:, request], request, np.where(keep, last, NEUTRAL)
            )
        allowed[:, last] = legal
        if last != NEUTRAL:
            allowed[:, last, OPPOSITE[last]] = False
    for node in range(n):
        for last in range(5):
            moves = np.flatnonzero(allowed[node, last])
            if len(moves):
                options[node, last] = moves[np.arange(4) % len(moves)]
                option_count[node, last] = len(moves)
            for choice in range(5):
                if allowed[node, last, choice]:
                    ghost_resolve[node, last, choice] = choice
                elif allowed[node, last, last]:
                    ghost_resolve[node, last, choice] = last
    ghost_resolve[m.lair] = NEUTRAL
    decides = np.repeat(m.is_junction[:, None], 5, axis=1)
    decides[:, NEUTRAL] = True
    arrays = (pacman_move, allowed, ghost_resolve, options, option_count, decides)
    result = MoveTables(m, *arrays)
    for array in arrays:
        array.flags.writeable = False
    return result
