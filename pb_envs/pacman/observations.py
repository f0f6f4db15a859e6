"""Observation encodings of a batch of games: ``"features"`` and ``"grid"``.

``features`` (the paper's "directions of the ghosts and the pills with respect to
Ms. Pac-Man", section 4.4), float32 in [0, 1], 25 numbers. For each direction d in UP,
RIGHT, DOWN, LEFT, a block of 5 at ``5 * d``:

    0 legal        1 if she has a neighbour in direction d
    1 pill         the distance, through the first move d, to the nearest pill
    2 power pill   ... to the nearest power pill
    3 ghost        ... to the nearest non-edible ghost outside the lair
    4 edible ghost ... to the nearest edible ghost

A distance "through the first move d" is ``1 + shortest path from the neighbour in
direction d``, divided by ``diameter + 1`` (197), so it lies in (0, 1]; it is 1 when the
move is illegal or there is no such target. Then:

    20      the longest remaining edible time of a ghost, divided by 200
    21..24  her current heading, one-hot over UP, RIGHT, DOWN, LEFT (all 0 when she
            stands still), since NEUTRAL means "keep going"

The blocks are what a learner may read per action (``metadata["action_features"]`` of
the envs with ``obs_type="features"``, :data:`ACTION_FEATURES`): for the move d, its
block of 5 and its heading bit ``21 + d``; NEUTRAL (4) has none, an empty list.

``grid``, uint8 planes of 31 x 28 tiles in {0, 1}, shape ``(9, 31, 28)``: 0 walls,
1 pills, 2 power pills, 3 Ms. Pac-Man, 4-7 Blinky, Pinky, Inky and Sue (outside the
lair), 8 edible ghosts. A character is drawn on the tile whose centre is nearest to its
node (a node halfway between two centres counts for the right or lower one).
"""

from __future__ import annotations

import functools

import numpy as np
from gymnasium import spaces

from pb_envs.pacman.maze import COLUMNS, FAR, ROWS, TILE_MAP, UNITS_PER_TILE, maze
from pb_envs.pacman.state import EDIBLE_TIME, N_GHOSTS, GameState

OBS_TYPES = ("features", "grid")
N_FEATURES = 25
GRID_PLANES = 9
ACTION_FEATURES = [[*range(5 * d, 5 * d + 5), 21 + d] for d in range(4)] + [[]]
"""The feature columns about each action UP, RIGHT, DOWN, LEFT, NEUTRAL (module docstring)."""


def observation_space(obs_type: str) -> spaces.Box:
    """The Box of one observation of ``obs_type``."""
    if obs_type == "features":
        return spaces.Box(0.0, 1.0, (N_FEATURES,), dtype=np.float32)
    return spaces.Box(0, 1, (GRID_PLANES, ROWS, COLUMNS), dtype=np.uint8)


def observation_metadata(obs_type: str) -> dict:
    """What the envs of ``obs_type`` add to their ``metadata``: ``"action_features"``
    (a fresh copy of :data:`ACTION_FEATURES`) for ``"features"``, nothing for ``"grid"``."""
    if obs_type == "features":
        return {"action_features": [list(block) for block in ACTION_FEATURES]}
    return {}


@functools.cache
def _feature_tables() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per-node lookups, so that a batch's features take a dozen numpy operations.

    ``first[node, d]``: the neighbour in direction d, or the lair (at distance FAR from
    everything) when there is none; ``legal[node, d]`` as float32;
    ``pill_distance[node, d, k]``: the distance from ``first[node, d]`` to pill k;
    ``starts``: where each target kind starts along the last axis of the distances
    (pills, power pills, 4 ghost slots, 4 edible ghost slots); ``scaled[d]``: the
    feature value of a shortest-path distance d from the first node.
    """
    m = maze()
    legal = m.neighbour[:, :4] >= 0
    first = np.where(legal, m.neighbour[:, :4], m.lair)
    pill_distance = m.distance[first[:, :, None], m.pill_nodes]
    n_pills = int((~m.is_power).sum())
    starts = np.array([0, n_pills, m.n_pills, m.n_pills + N_GHOSTS])
    scale = m.max_distance + 1
    scaled = np.minimum((np.arange(FAR + 1) + 1) / scale, 1.0).astype(np.float32)
    return first, legal.astype(np.float32), pill_distance, starts, scaled


def features(s: GameState) -> np.ndarray:
    """The ``(n, 25)`` feature observations of a batch (layout in the module docstring)."""
    first_of, legal_of, pill_distance, starts, scaled = _feature_tables()
    n = len(s)
    first = first_of[s.pacman]
    edible = s.edible > 0
    targets = np.concatenate((s.pills[:, :-1], ~edible, edible), axis=1)
    to_ghosts = maze().distance[first[:, :, None], s.ghosts[:, None, :]]
    distances = np.concatenate((pill_distance[s.pacman], to_ghosts, to_ghosts), axis=2)
    nearest = np.minimum.reduceat(np.where(targets[:, None, :], distances, FAR), starts, axis=2)
    out = np.empty((n, N_FEATURES), dtype=np.float32)
    blocks = out[:, :20].reshape(n, 4, 5)
    blocks[:, :, 0] = legal_of[s.pacman]
    blocks[:, :, 1:] = scaled[nearest]
    out[:, 20] = np.maximum.reduce(s.edible, axis=1) / EDIBLE_TIME
    out[:, 21:] = HEADINGS[s.pacman_dir]
    return out


HEADINGS = np.eye(5, 4, dtype=np.float32)
"""Her heading one-hot, indexed by direction (NEUTRAL: all zero)."""


@functools.cache
def _grid_tables() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    m = maze()
    tile_of = np.zeros((m.n_nodes + 1, 2), dtype=np.int64)  # the lair: tile (0, 0), a wall
    tile_of[: m.n_nodes, 0] = (m.xy[:, 1] + UNITS_PER_TILE // 2) // UNITS_PER_TILE
    tile_of[: m.n_nodes, 1] = ((m.xy[:, 0] + UNITS_PER_TILE // 2) // UNITS_PER_TILE) % COLUMNS
    walls = np.array([[ch == "#" for ch in row] for row in TILE_MAP], dtype=np.uint8)
    pill_tiles = tile_of[m.pill_nodes]
    return tile_of, walls, pill_tiles[~m.is_power], pill_tiles[m.is_power]


def grid(s: GameState) -> np.ndarray:
    """The ``(n, 9, 31, 28)`` uint8 planes of a batch (layout in the module docstring)."""
    m = maze()
    tile_of, walls, pill_tiles, power_tiles = _grid_tables()
    n = len(s)
    rows = np.arange(n)
    out = np.zeros((n, GRID_PLANES, ROWS, COLUMNS), dtype=np.uint8)
    out[:, 0] = walls
    out[:, 1, pill_tiles[:, 0], pill_tiles[:, 1]] = s.pills[:, :-1][:, ~m.is_power]
    out[:, 2, power_tiles[:, 0], power_tiles[:, 1]] = s.pills[:, :-1][:, m.is_power]
    pacman = tile_of[s.pacman]
    out[rows, 3, pacman[:, 0], pacman[:, 1]] = 1
    ghosts = tile_of[s.ghosts]
    outside = s.lair == 0
    planes = 4 + np.arange(N_GHOSTS)
    out[rows[:, None], planes, ghosts[..., 0], ghosts[..., 1]] = outside
    edible = outside & (s.edible > 0)
    game, ghost = np.nonzero(edible)
    out[game, 8, ghosts[game, ghost, 0], ghosts[game, ghost, 1]] = 1
    return out


OBSERVERS = {"features": features, "grid": grid}
