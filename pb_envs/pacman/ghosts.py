"""Ghost controllers: the simulator's random ghosts, uniform legal ghosts, and the hook.

A ghost controller is any callable ``controller(state, deciding, uniforms) -> moves``:

- ``state``: the :class:`~pb_envs.pacman.state.GameState` of the batch, before the
  ghosts move (read it, never write it);
- ``deciding``: ``(n, 4)`` bool, the ghosts that are asked this tick: outside the lair,
  allowed to move this tick, and on a junction or on the lair's exit node;
- ``uniforms``: ``(n, 4)`` float64 draws from U[0, 1), one per ghost, taken from the
  env's seeded generator every tick, so that a controller that uses them replays
  exactly from the seed;
- returns ``(n, 4)`` integer moves in 0..4 (UP, RIGHT, DOWN, LEFT, NEUTRAL); only the
  entries where ``deciding`` is True are used.

The engine applies a returned move only if it is legal and not a reversal; otherwise
the ghost keeps its direction if it can, else takes a uniformly random legal
non-reversing direction (the simulator's fall-through, spec step 3). Controllers that
need more randomness than the uniforms should own a generator seeded by the user.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from pb_core.checks import check_choice
from pb_envs.pacman.state import GameState
from pb_envs.pacman.tables import tables

GhostController = Callable[[GameState, np.ndarray, np.ndarray], np.ndarray]


def random_ghosts(state: GameState, deciding: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
    """The simulator's random ghosts: a uniform draw from all five moves, legal or not.

    An illegal, reversing or NEUTRAL draw falls through to the engine's rule, so a ghost
    goes straight with probability 0.8 at a three-way junction entered along the through
    corridor and 0.6 at a four-way junction (spec, "Random ghosts").
    """
    return (uniforms * 5).astype(np.int64)


def uniform_legal_ghosts(
    state: GameState, deciding: np.ndarray, uniforms: np.ndarray
) -> np.ndarray:
    """A uniform draw over the legal non-reversing moves (the spec's named alternative)."""
    t = tables()
    return t.ghost_random_move(state.ghosts, state.ghost_dirs, uniforms)


GHOST_CONTROLLERS: dict[str, GhostController] = {
    "random": random_ghosts,
    "uniform": uniform_legal_ghosts,
}


def ghost_controller(ghosts: Any) -> GhostController:
    """A controller from its name in :data:`GHOST_CONTROLLERS`, or a user callable as is."""
    if callable(ghosts):
        return _checked(ghosts)
    name = check_choice("ghosts", ghosts, list(GHOST_CONTROLLERS), more=" or a callable")
    return GHOST_CONTROLLERS[name]


def _checked(controller: GhostController) -> GhostController:
    """A user controller whose answers are checked before the engine indexes with them."""

    def checked(state: GameState, deciding: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        moves = np.asarray(controller(state, deciding, uniforms))
        if (
            moves.shape != deciding.shape
            or not np.issubdtype(moves.dtype, np.integer)
            or ((moves < 0) | (moves > 4)).any()
        ):
            raise ValueError(
                f"invalid ghost moves {moves.tolist()!r} from {controller!r}: expected "
                f"integers in 0..4 of shape {deciding.shape}"
            )
        return moves

    return checked
