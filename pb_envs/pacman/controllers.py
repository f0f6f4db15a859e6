"""The four reference Ms. Pac-Man controllers (the leaderboard's reference rows).

They follow the project's controller protocol (as :mod:`agents.reference` does):

- ``Controller(env, seed=None)``: built for the env it drives, the single env (under
  ``gym.make``'s wrappers or not) or the vector env; the random ones draw from a
  generator seeded with ``seed`` (anything :func:`numpy.random.default_rng` takes: an
  int, None, or a spawned ``SeedSequence``), the others ignore it.
- ``act(observations, deterministic=False) -> (n,)`` moves in 0..4 for the batch of
  observations the env just returned: ``(num_envs,)`` for the vector env; for the single
  env, pass a batch of one and get ``(1,)``. The rules need the game, not the
  features, so ``act`` reads it from the env (``env.unwrapped.game``) and the
  observations only give the batch size. ``deterministic`` is accepted for the common
  interface with the learners and changes nothing: a controller has one way to play.
- ``moves(state)``: the same decision straight on a
  :class:`~pb_envs.pacman.state.GameState` of ``n`` games, with no env
  (:func:`play_games` uses it).

The controllers, by their names in :data:`CONTROLLERS`:

- ``"random"``, :class:`RandomController`: uniform over the five moves every tick (the
  spec's reference row, about 500 points in the original simulator).
- ``"random-no-reverse"``, :class:`RandomNoReverseController`: uniform over the legal
  moves that do not reverse her direction, every tick (so she only turns at junctions
  and corners).
- ``"greedy"``, :class:`GreedyPillController`: the shortest path to the nearest pill or
  power pill, ghosts ignored (the simulator's ``NearestPillPacMan``: about 2,750
  points, level cleared about 85% of the time). Ties go to the pill listed first and to
  the first move in the order UP, RIGHT, DOWN, LEFT, as in the simulator.
- ``"starter"``, :class:`StarterController`: the simulator's rule-based
  ``StarterPacMan`` (spec, "The simulator's rule-based starter player"): flee the first
  ghost in the order Blinky, Pinky, Inky, Sue that is non-edible, out of the lair and
  closer than 20; else, if some ghost out of the lair is edible, chase the nearest
  edible one at any distance; else go to the nearest pill or power pill.

:func:`play_games` plays a batch of first-level games to their ends with a controller
(the reference-score benchmark and tests use it).
"""

from __future__ import annotations

import abc
from collections.abc import Callable
from typing import Any

import numpy as np

from pb_core.checks import check_positive_int
from pb_envs.pacman.ghosts import GhostController, random_ghosts
from pb_envs.pacman.maze import FAR, maze
from pb_envs.pacman.play import play
from pb_envs.pacman.state import GameState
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


Seed = int | np.random.SeedSequence | None


class PacManController(abc.ABC):
    """The protocol's ``__init__`` and ``act`` over a rule ``moves(state)`` of the subclass."""

    def __init__(self, env: Any, seed: Seed = None):
        if not hasattr(getattr(env, "unwrapped", None), "game"):
            raise ValueError(
                f"invalid env {env!r}: expected a Ms. Pac-Man env (one whose unwrapped env "
                "has the game)"
            )
        self.env = env

    def act(
        self, observations: np.ndarray, deterministic: bool = False, rows: Any = None
    ) -> np.ndarray:
        # The env's reset replaces its game, so it is looked up on every call.
        state = self.env.unwrapped.game
        if state is None:
            raise RuntimeError("call reset() on the env before act(): it reads the env's game")
        if rows is not None:
            state = state.take(np.asarray(rows))
        if len(observations) != len(state):
            raise ValueError(
                f"invalid observations of {len(observations)} rows: expected a batch of "
                f"the env's {len(state)} games"
            )
        return self.moves(state)

    @abc.abstractmethod
    def moves(self, state: GameState) -> np.ndarray:
        """``(n,)`` moves in 0..4 for the ``n`` games of ``state``."""


class RandomController(PacManController):
    """Uniform over UP, RIGHT, DOWN, LEFT, NEUTRAL every tick."""

    def __init__(self, env: Any, seed: Seed = None):
        super().__init__(env)
        self.rng = np.random.default_rng(seed)

    def moves(self, state: GameState) -> np.ndarray:
        return self.rng.integers(0, 5, size=len(state))


class RandomNoReverseController(PacManController):
    """Uniform over the legal moves that do not reverse her direction, every tick."""

    def __init__(self, env: Any, seed: Seed = None):
        super().__init__(env)
        self.rng = np.random.default_rng(seed)

    def moves(self, state: GameState) -> np.ndarray:
        uniforms = self.rng.random(len(state))
        return tables().ghost_random_move(state.pacman, state.pacman_dir, uniforms)


class GreedyPillController(PacManController):
    """The shortest path to the nearest pill or power pill; ghosts ignored."""

    def moves(self, state: GameState) -> np.ndarray:
        return _moves_towards(state, nearest_pill_node(state))


class StarterController(PacManController):
    """The simulator's ``StarterPacMan``, rule by rule (``shared/specs/pacman.md``):

    1. if a ghost is non-edible, out of the lair and at path distance < ``flee_distance``
       (20), take the move away from it: the first such ghost in the fixed order Blinky,
       Pinky, Inky, Sue, not the nearest one;
    2. else, if any ghost out of the lair is edible, take the move towards the nearest
       edible one, at any distance;
    3. else the move towards the nearest pill or power pill (as :class:`GreedyPillController`).

    "Away" is the move whose next node is farthest from the ghost, "towards" the first
    move of a shortest path; ties go to the first move in the order UP, RIGHT, DOWN,
    LEFT, and among equally near targets to the first ghost, or the pill listed first.

    ``chase_distance`` (an option, not the simulator's rule; None, the default, is no
    limit): rule 2 applies only when the nearest edible ghost is closer than this.
    Only edible ghosts out of the lair are ever compared with it, so no value can make
    her chase a ghost that is not edible.
    """

    def __init__(
        self,
        env: Any,
        seed: Seed = None,
        flee_distance: int = 20,
        chase_distance: int | None = None,
    ):
        super().__init__(env)
        self.flee_distance = check_positive_int("flee_distance", flee_distance)
        self.chase_distance = (
            None if chase_distance is None else check_positive_int("chase_distance", chase_distance)
        )

    def moves(self, state: GameState) -> np.ndarray:
        m = maze()
        rows = np.arange(len(state))
        distances = m.distance[state.pacman[:, None], state.ghosts].astype(np.int64)
        outside = state.lair == 0
        edible = outside & (state.edible > 0)
        threat = outside & ~edible & (distances < self.flee_distance)
        flee = threat.any(axis=1)
        prey = np.where(edible, distances, np.iinfo(np.int64).max)
        nearest_prey = prey.argmin(axis=1)
        chase = ~flee & edible.any(axis=1)
        if self.chase_distance is not None:
            chase &= prey[rows, nearest_prey] < self.chase_distance
        moves = _moves_towards(state, nearest_pill_node(state))
        if chase.any():
            chased = _moves_towards(state, state.ghosts[rows, nearest_prey])
            moves = np.where(chase, chased, moves)
        if flee.any():
            first_threat = threat.argmax(axis=1)
            fled = _moves_towards(state, state.ghosts[rows, first_threat], away=True)
            moves = np.where(flee, fled, moves)
        return moves


TickObserver = Callable[[np.ndarray, GameState, GameState, np.ndarray, np.ndarray], None]
"""``on_tick(rows, before, after, rewards, life_lost)``: the games ``rows`` (indices into
the batch) before and after one tick, with the tick's rewards and lost lives."""


def play_games(
    controller,
    games: int,
    rng: np.random.Generator,
    ghosts: GhostController = random_ghosts,
    on_tick: TickObserver | None = None,
) -> GameState:
    """``games`` first-level games to their ends (cleared, game over, or 4,000 ticks),
    played at once through the envs' step function; returns the final states.

    ``controller`` is anything with ``moves(state) -> moves``; the ghosts draw from
    ``rng``. ``on_tick``, if given, sees every tick of the running games (the score
    breakdown of ``benchmarks/pacman_reference_scores.py`` counts events with it).
    """
    state = GameState(games)
    running = np.arange(games)
    while len(running):
        live = state.take(running)
        before = live.copy() if on_tick is not None else None
        rewards, life_lost, _ = play(live, controller.moves(live), rng, ghosts, "tick")
        if on_tick is not None:
            on_tick(running, before, live, rewards, life_lost)
        state.put(running, live)
        running = running[~(live.terminated | live.truncated)]
    return state


CONTROLLERS: dict[str, type[PacManController]] = {
    "random": RandomController,
    "random-no-reverse": RandomNoReverseController,
    "greedy": GreedyPillController,
    "starter": StarterController,
}
"""The reference controllers by name; each is built as ``CONTROLLERS[name](env, seed)``."""
