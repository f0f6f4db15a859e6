"""Maze A's movement graph against the counts and facts of shared/specs/pacman.md."""

import numpy as np

from pb_envs.pacman.maze import DOWN, FAR, LEFT, NEUTRAL, RIGHT, TILE_MAP, UP, maze
from pb_envs.pacman.tables import tables


def node(x: int, y: int) -> int:
    return maze().node_at(x, y)


def test_node_junction_and_pill_counts():
    m = maze()
    degree = (m.neighbour[: m.lair, :4] >= 0).sum(axis=1)
    tile_centres = ((m.xy % 4) == 0).all(axis=1).sum()
    assert m.n_nodes == 1292
    assert tile_centres == 308
    assert m.is_junction.sum() == 38
    assert (degree >= 2).all(), "no dead ends"
    assert int(m.is_power.sum()) == 4 and m.n_pills == 224
    assert sum(row.count(".") for row in TILE_MAP) == 220


def test_edges_are_symmetric_and_one_unit_long():
    m = maze()
    for move, back in ((UP, DOWN), (RIGHT, LEFT)):
        has = np.flatnonzero(m.neighbour[: m.lair, move] >= 0)
        assert (m.neighbour[m.neighbour[has, move], back] == has).all()
    assert (m.neighbour[:, NEUTRAL] == np.arange(m.n_nodes + 1)).all()


def test_tunnels_wrap_by_one_unit():
    m = maze()
    for y in (32, 68):
        west, east = node(0, y), node(108, y)
        assert m.neighbour[west, LEFT] == east and m.neighbour[east, RIGHT] == west
        assert m.distance[west, east] == 1
    # No other row wraps.
    assert m.neighbour[node(4, 4), LEFT] == -1


def test_distances_are_shortest_paths():
    m = maze()
    d = m.distance
    assert d.dtype == np.int16
    assert (d[: m.lair, : m.lair] == d[: m.lair, : m.lair].T).all()
    assert (np.diag(d)[: m.lair] == 0).all()
    assert d[node(4, 4), node(8, 4)] == 4  # adjacent tile centres
    # Triangle equality along every edge: |d(a, x) - d(b, x)| <= 1 for neighbours a, b.
    neighbours = m.neighbour[: m.lair, :4]
    a, direction = np.nonzero(neighbours >= 0)
    b = neighbours[a, direction]
    assert np.abs(d[a, : m.lair].astype(int) - d[b, : m.lair]).max() == 1
    assert (d[m.lair, : m.lair] == FAR).all() and (d[: m.lair, m.lair] == FAR).all()


def test_start_nodes_and_cache():
    m = maze()
    assert tuple(m.xy[m.pacman_start]) == (4 * 13 + 2, 4 * 23)
    assert tuple(m.xy[m.ghost_exit]) == (4 * 13 + 2, 4 * 11)
    assert maze() is m and tables() is tables()
    assert not m.distance.flags.writeable


def test_pacman_move_table_is_request_then_last_then_still():
    t = tables()
    corner = node(4, 4)  # top-left corner: RIGHT and DOWN only
    assert t.pacman_move[corner, LEFT, RIGHT] == RIGHT
    assert t.pacman_move[corner, DOWN, UP] == DOWN  # illegal request: keep going
    assert t.pacman_move[corner, LEFT, UP] == NEUTRAL  # neither legal: stand still
    assert t.pacman_move[corner, RIGHT, NEUTRAL] == RIGHT
    assert t.pacman_move[corner, LEFT, LEFT] == NEUTRAL
