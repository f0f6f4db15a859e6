"""The first level's constants and :class:`GameState`, the arrays of a batch of games.

Spec: ``shared/specs/pacman.md``, "Constants". This is the data every other module of
the game reads: the tick (:mod:`~pb_envs.pacman.engine`), the ghost controllers
(:mod:`~pb_envs.pacman.ghosts`), the observations, the renderer and the envs. It
imports nothing of the game but the maze, so none of them import each other for it.
"""

from __future__ import annotations

import numpy as np

from pb_envs.pacman.maze import LEFT, NEUTRAL, maze

PILL_SCORE, POWER_PILL_SCORE = 10, 50
GHOST_SCORE = 200
LIVES = 3
EXTRA_LIFE_SCORE = 10_000
EDIBLE_TIME = 200
INITIAL_LAIR_TIMES = (40, 60, 80, 100)
EATEN_LAIR_TIME = 40
REVERSAL_PROBABILITY = 0.0015
EAT_DISTANCE = 2
LEVEL_TICKS = 4000
MAX_SCORE = 14_400
N_GHOSTS = 4
GHOST_NAMES = ("Blinky", "Pinky", "Inky", "Sue")


class GameState:
    """``n`` games as arrays; row ``i`` of every array is game ``i``.

    Attributes:
        pacman, pacman_dir: ``(n,)`` Ms. Pac-Man's node and last direction (0..4).
        ghosts, ghost_dirs: ``(n, 4)`` each ghost's node (the lair node inside the lair)
            and last direction (NEUTRAL before its first move out of the lair).
        edible, lair: ``(n, 4)`` remaining edible ticks and lair ticks.
        pills: ``(n, 225)`` which pills remain; columns follow ``maze().pill_nodes`` and
            the last column is always False (the target of "no pill on this node").
        pills_left, score, lives, multiplier, level_tick: ``(n,)`` counters.
        extra_life_given, game_over: ``(n,)`` flags.
    """

    FIELDS = (
        "pacman", "pacman_dir", "ghosts", "ghost_dirs", "edible", "lair", "pills",
        "pills_left", "score", "lives", "multiplier", "level_tick", "extra_life_given",
        "game_over",
    )

    def __init__(self, n: int):
        m = maze()
        self.pacman = np.full(n, m.pacman_start, dtype=np.int64)
        self.pacman_dir = np.full(n, LEFT, dtype=np.int64)
        self.ghosts = np.full((n, N_GHOSTS), m.lair, dtype=np.int64)
        self.ghost_dirs = np.full((n, N_GHOSTS), NEUTRAL, dtype=np.int64)
        self.edible = np.zeros((n, N_GHOSTS), dtype=np.int64)
        self.lair = np.tile(np.array(INITIAL_LAIR_TIMES, dtype=np.int64), (n, 1))
        self.pills = np.ones((n, m.n_pills + 1), dtype=np.bool_)
        self.pills[:, -1] = False
        self.pills_left = np.full(n, m.n_pills, dtype=np.int64)
        self.score = np.zeros(n, dtype=np.int64)
        self.lives = np.full(n, LIVES, dtype=np.int64)
        self.multiplier = np.ones(n, dtype=np.int64)
        self.level_tick = np.zeros(n, dtype=np.int64)
        self.extra_life_given = np.zeros(n, dtype=np.bool_)
        self.game_over = np.zeros(n, dtype=np.bool_)

    def __len__(self) -> int:
        return len(self.pacman)

    def take(self, rows: np.ndarray) -> GameState:
        """A copy of some games (an index array or a bool mask)."""
        sub = GameState.__new__(GameState)
        for name in self.FIELDS:
            setattr(sub, name, getattr(self, name)[rows])
        return sub

    def put(self, rows: np.ndarray, games: GameState) -> None:
        """Overwrite some games with ``games`` (as many as ``rows`` selects)."""
        for name in self.FIELDS:
            getattr(self, name)[rows] = getattr(games, name)

    def copy(self) -> GameState:
        """An independent copy of every game (no array shared with ``self``)."""
        twin = GameState.__new__(GameState)
        for name in self.FIELDS:
            setattr(twin, name, getattr(self, name).copy())
        return twin

    @property
    def cleared(self) -> np.ndarray:
        """The level is cleared: every pill eaten (the goal of an episode)."""
        return self.pills_left == 0

    @property
    def terminated(self) -> np.ndarray:
        """Level cleared or game over."""
        return self.cleared | self.game_over

    @property
    def truncated(self) -> np.ndarray:
        """The level clock reached :data:`LEVEL_TICKS` with the episode still running."""
        return (self.level_tick >= LEVEL_TICKS) & ~self.terminated
