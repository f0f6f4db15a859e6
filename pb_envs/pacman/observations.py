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

``grid``, uint8 planes of 31 x 28 tiles in {0, 1}, shape ``(9, 31, 28)``: 0 walls,
1 pills, 2 power pills, 3 Ms. Pac-Man, 4-7 Blinky, Pinky, Inky and Sue (outside the
lair), 8 edible ghosts. A character is drawn on the tile whose centre is nearest to its
node (a node halfway between two centres counts for the right or lower one).
"""

from __future__ import annotations

import functools

import numpy as np
from gymnasium import spaces

from pb_envs.pacman.engine import EDIBLE_TIME, N_GHOSTS, GameState
from pb_envs.pacman.maze import COLUMNS, FAR, ROWS, TILE_MAP, UNITS_PER_TILE, maze

OBS_TYPES = ("features", "grid")
N_FEATURES = 25
GRID_PLANES = 9


def observation_space(obs_type: str) -> spaces.Box:
    """The Box of one observation of ``obs_type``."""
    if obs_type == "features":
        return spaces.Box(0.0, 1.0, (N_FEATURES,), dtype=np.float32)
    return spaces.Box(0, 1, (GRID_PLANES, ROWS, COLUMNS), dtype=np.uint8)


def check_obs_type(obs_type: object) -> str:
    if obs_type not in OBS_TYPES:
        raise ValueError(
            f"invalid obs_type {obs_type!r}: expected one of "
            f"{', '.join(repr(name) for name in OBS_TYPES)}"
        )
    return str(obs_type)


@functools.cache
def _feature_tables() -> tuple[np.ndarray, np.ndarray, float]:
    m = maze()
    pill_distance = np.ascontiguousarray(m.distance[:, m.pill_nodes])
    first_power = int(np.flatnonzero(m.is_power)[0])
    return pill_distance, np.array([first_power]), float(m.max_distance + 1)


def features(s: GameState) -> np.ndarray:
    """The ``(n, 25)`` feature observations of a batch (layout in the module docstring)."""
    m = maze()
    pill_distance, (first_power,), scale = _feature_tables()
    n = len(s)
    neighbours = m.neighbour[s.pacman, :4]
    legal = neighbours >= 0
    starts = np.where(legal, neighbours, m.lair)
    to_pills = np.where(s.pills[:, None, :-1], pill_distance[starts], FAR)
    to_ghosts = m.distance[starts[:, :, None], s.ghosts[:, None, :]]
    edible = (s.edible > 0)[:, None, :]
    out = np.empty((n, N_FEATURES), dtype=np.float32)
    blocks = out[:, :20].reshape(n, 4, 5)
    blocks[:, :, 0] = legal
    blocks[:, :, 1] = to_pills[:, :, :first_power].min(axis=2, initial=FAR)
    blocks[:, :, 2] = to_pills[:, :, first_power:].min(axis=2, initial=FAR)
    blocks[:, :, 3] = np.where(edible, FAR, to_ghosts).min(axis=2)
    blocks[:, :, 4] = np.where(edible, to_ghosts, FAR).min(axis=2)
    distances = blocks[:, :, 1:]
    np.minimum((distances + 1) / scale, 1.0, out=distances)
    out[:, 20] = s.edible.max(axis=1) / EDIBLE_TIME
    out[:, 21:] = s.pacman_dir[:, None] == np.arange(4)
    return out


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
