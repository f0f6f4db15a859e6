"""Maze A of Ms. Pac-Man vs Ghosts: the spec's tile map turned into the movement graph.

Spec: ``shared/specs/pacman.md``, "Maze A" and "From tiles to the movement graph". Every
tile centre (c, r) is a node at (4c, 4r); between two adjacent walkable tile centres lie
3 more nodes, so characters move one unit per tick; rows 8 and 17 wrap from column 0 to
column 27 by a single one-unit edge. The ghost lair is one extra node, index
:data:`LAIR` (= the number of walkable nodes), with no neighbours and at distance
:data:`FAR` from everything, so a ghost inside it can never collide.

Nodes are numbered in reading order (top row first, left to right). Directions are the
simulator's: 0 UP, 1 RIGHT, 2 DOWN, 3 LEFT, 4 NEUTRAL; the opposite of d < 4 is
(d + 2) mod 4 and NEUTRAL is its own opposite. ``neighbour[node, NEUTRAL] == node``, so
"stand still" is a move like the others in the engine's tables.

:func:`maze` builds everything once per process (the all-pairs distances take a few
tenths of a second) and caches it.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

TILE_MAP = (
    "############################",
    "#......##..........##......#",
    "#o####.##.########.##.####o#",
    "#.####.##.########.##.####.#",
    "#..........................#",
    "###.##.#####.##.#####.##.###",
    "###.##.#####.##.#####.##.###",
    "###.##.#####.##.#####.##.###",
    "   .##.......##.......##.   ",
    "###.##### ######## #####.###",
    "###.##### ######## #####.###",
    "###.                    .###",
    "###.##### ######## #####.###",
    "###.##### ######## #####.###",
    "###.##    ########    ##.###",
    "###.## ## ######## ## ##.###",
    "###.## ## ######## ## ##.###",
    "   .   ##          ##   .   ",
    "###.######## ## ########.###",
    "###.######## ## ########.###",
    "###.......   ##   .......###",
    "###.#####.########.#####.###",
    "###.#####.########.#####.###",
    "#............  ............#",
    "#.####.#####.##.#####.####.#",
    "#.####.#####.##.#####.####.#",
    "#.####.##....##....##.####.#",
    "#o####.##.########.##.####o#",
    "#.####.##.########.##.####.#",
    "#..........................#",
    "############################",
)
COLUMNS, ROWS = 28, 31
UNITS_PER_TILE = 4
TUNNEL_ROWS = (8, 17)

UP, RIGHT, DOWN, LEFT, NEUTRAL = range(5)
MOVE_NAMES = ("UP", "RIGHT", "DOWN", "LEFT", "NEUTRAL")
OPPOSITE = np.array([DOWN, LEFT, UP, RIGHT, NEUTRAL], dtype=np.int8)
STEPS = ((0, -1), (1, 0), (0, 1), (-1, 0))
"""(dx, dy) of UP, RIGHT, DOWN, LEFT in node units (y grows downwards)."""

PACMAN_START_TILE = (13, 23)
GHOST_EXIT_TILE = (13, 11)
START_OFFSET = 2
"""Both start nodes are this many units right of their tile's centre."""

FAR = 10_000
"""The distance to or from the lair node: beyond any collision or feature range, and
small enough that ``FAR + FAR`` still fits in int16."""


@dataclass(frozen=True)
class Maze:
    """The movement graph and its precomputed tables (all read-only numpy arrays).

    Attributes:
        xy: ``(n_nodes, 2)`` node coordinates (x, y) in units; tile (c, r) is (4c, 4r).
        neighbour: ``(n_nodes + 1, 5)`` next node per direction, -1 where there is no
            edge; the NEUTRAL column is the node itself; the lair row is -1 but for
            NEUTRAL.
        is_junction: ``(n_nodes + 1,)`` more than two neighbours (False for the lair).
        distance: ``(n_nodes + 1, n_nodes + 1)`` int16 shortest-path lengths, tunnels
            included; :data:`FAR` to and from the lair.
        pill_nodes: ``(224,)`` the node of every pill: the 220 pills in node order, then
            the 4 power pills in node order.
        is_power: ``(224,)`` which of them are power pills.
        pill_at: ``(n_nodes + 1,)`` the pill index on a node, -1 if none.
        pacman_start, ghost_exit, lair: node indices.
    """

    xy: np.ndarray
    neighbour: np.ndarray
    is_junction: np.ndarray
    distance: np.ndarray
    pill_nodes: np.ndarray
    is_power: np.ndarray
    pill_at: np.ndarray
    pacman_start: int
    ghost_exit: int
    lair: int

    @property
    def n_nodes(self) -> int:
        """Walkable nodes (the lair not counted)."""
        return len(self.xy)

    @property
    def n_pills(self) -> int:
        """Pills and power pills together."""
        return len(self.pill_nodes)

    def node_at(self, x: int, y: int) -> int:
        """The index of the node at (x, y) in units (tile (c, r) is (4c, 4r))."""
        found = np.flatnonzero((self.xy[:, 0] == x) & (self.xy[:, 1] == y))
        if not len(found):
            raise ValueError(f"invalid node position ({x}, {y}): not a walkable node of maze A")
        return int(found[0])

    @property
    def max_distance(self) -> int:
        """The graph's diameter: the longest shortest path between two walkable nodes."""
        return int(self.distance[: self.lair, : self.lair].max())


def _walkable(c: int, r: int) -> bool:
    return 0 <= c < COLUMNS and 0 <= r < ROWS and TILE_MAP[r][c] != "#"


def _node_coordinates() -> list[tuple[int, int]]:
    """Tile centres and the 3 nodes on every edge between adjacent walkable tiles."""
    points = set()
    for r in range(ROWS):
        for c in range(COLUMNS):
            if not _walkable(c, r):
                continue
            x, y = UNITS_PER_TILE * c, UNITS_PER_TILE * r
            points.add((x, y))
            if _walkable(c + 1, r):
                points.update((x + k, y) for k in range(1, UNITS_PER_TILE))
            if _walkable(c, r + 1):
                points.update((x, y + k) for k in range(1, UNITS_PER_TILE))
    return sorted(points, key=lambda p: (p[1], p[0]))


def _neighbour_table(coordinates: list[tuple[int, int]]) -> np.ndarray:
    index = {p: i for i, p in enumerate(coordinates)}
    n = len(coordinates)
    width = UNITS_PER_TILE * (COLUMNS - 1)
    tunnel_ys = {UNITS_PER_TILE * r for r in TUNNEL_ROWS}
    neighbour = np.full((n + 1, 5), -1, dtype=np.int32)
    neighbour[:, NEUTRAL] = np.arange(n + 1)
    for i, (x, y) in enumerate(coordinates):
        for move, (dx, dy) in enumerate(STEPS):
            target = (x + dx, y + dy)
            if y in tunnel_ys and target[0] in (-1, width + 1):
                target = (width if target[0] < 0 else 0, y)
            neighbour[i, move] = index.get(target, -1)
    return neighbour


def _all_pairs_distances(neighbour: np.ndarray) -> np.ndarray:
    """Breadth-first search from every node at once, frontier as (source, node) pairs."""
    n = len(neighbour) - 1
    steps = neighbour[:n, :4]
    distance = np.full((n + 1, n + 1), FAR, dtype=np.int16)
    sources = np.arange(n)
    nodes = np.arange(n)
    distance[sources, nodes] = 0
    depth = 0
    while len(sources):
        depth += 1
        next_nodes = steps[nodes].ravel()
        next_sources = np.repeat(sources, 4)
        keep = next_nodes >= 0
        next_sources, next_nodes = next_sources[keep], next_nodes[keep]
        fresh = distance[next_sources, next_nodes] == FAR
        pairs = np.unique(next_sources[fresh] * n + next_nodes[fresh])
        sources, nodes = pairs // n, pairs % n
        distance[sources, nodes] = depth
    return distance


@functools.cache
def maze() -> Maze:
    """Maze A, built on first use and shared by every env of the process."""
    coordinates = _node_coordinates()
    neighbour = _neighbour_table(coordinates)
    n = len(coordinates)
    is_junction = np.zeros(n + 1, dtype=np.bool_)
    is_junction[:n] = (neighbour[:n, :4] >= 0).sum(axis=1) > 2
    index = {p: i for i, p in enumerate(coordinates)}

    def tile_nodes(symbol: str) -> list[int]:
        return sorted(
            index[(UNITS_PER_TILE * c, UNITS_PER_TILE * r)]
            for r in range(ROWS)
            for c in range(COLUMNS)
            if TILE_MAP[r][c] == symbol
        )

    pills, power_pills = tile_nodes("."), tile_nodes("o")
    pill_nodes = np.array(pills + power_pills, dtype=np.int32)
    is_power = np.zeros(len(pill_nodes), dtype=np.bool_)
    is_power[len(pills) :] = True
    pill_at = np.full(n + 1, -1, dtype=np.int32)
    pill_at[pill_nodes] = np.arange(len(pill_nodes))

    def start_node(tile: tuple[int, int]) -> int:
        c, r = tile
        return index[(UNITS_PER_TILE * c + START_OFFSET, UNITS_PER_TILE * r)]

    arrays = {
        "xy": np.array(coordinates, dtype=np.int32),
        "neighbour": neighbour,
        "is_junction": is_junction,
        "distance": _all_pairs_distances(neighbour),
        "pill_nodes": pill_nodes,
        "is_power": is_power,
        "pill_at": pill_at,
    }
    for array in arrays.values():
        array.flags.writeable = False
    return Maze(
        **arrays,
        pacman_start=start_node(PACMAN_START_TILE),
        ghost_exit=start_node(GHOST_EXIT_TILE),
        lair=n,
    )
