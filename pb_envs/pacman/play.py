"""A player's step of a batch of games: one tick or a run to the next junction, and the
moves a player may ask for.

Every front end steps the game through :func:`play`: the Gymnasium env and its vector
env (:mod:`~pb_envs.pacman.env`), the PettingZoo env (:mod:`~pb_envs.pacman.parallel`)
and the reference controllers' :func:`~pb_envs.pacman.controllers.play_games`, so they
all play the same game from the same draws.
"""

from __future__ import annotations

import functools

import numpy as np

from pb_envs.pacman.engine import advance, draw_uniforms
from pb_envs.pacman.ghosts import GhostController
from pb_envs.pacman.maze import NEUTRAL, maze
from pb_envs.pacman.state import GameState
from pb_envs.pacman.tables import tables

DECISIONS = ("tick", "junction")
"""What one step is: one tick, or a run along the corridor to the next decision."""


def ends_junction_step(s: GameState, life_lost: np.ndarray) -> np.ndarray:
    """Games whose junction-mode step is over after a tick: she is on a decision point (a
    junction, standing still, just lost a life) or the episode ended. Public, so that a
    tick-by-tick recording can be cut into junction steps by this same test."""
    return (
        life_lost
        | s.terminated
        | s.truncated
        | maze().is_junction[s.pacman]
        | (s.pacman_dir == NEUTRAL)
    )


def play(
    s: GameState,
    actions: np.ndarray,
    rng: np.random.Generator,
    ghosts: GhostController,
    decision: str,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One env step of every game in ``s``: ``(rewards, life_lost, ticks)``.

    ``decision="tick"`` runs one tick. ``decision="junction"`` runs the first tick with
    the requested move, then follows the corridor (the only non-reversing legal move)
    until she reaches a junction, stands still, loses a life or the episode ends; the
    rewards of those ticks are summed. Games that finish early wait (and draw nothing)
    while the others run on.
    """
    rewards, life_lost = advance(s, actions, draw_uniforms(rng, len(s)), ghosts)
    ticks = np.ones(len(s), dtype=np.int64)
    if decision == "tick":
        return rewards, life_lost, ticks
    t = tables()
    running = np.flatnonzero(~ends_junction_step(s, life_lost))
    while len(running):
        sub = s if len(running) == len(s) else s.take(running)
        corridor = t.options[sub.pacman, sub.pacman_dir, 0]
        sub_rewards, sub_lost = advance(sub, corridor, draw_uniforms(rng, len(sub)), ghosts)
        if sub is not s:
            s.put(running, sub)
        rewards[running] += sub_rewards
        life_lost[running] |= sub_lost
        ticks[running] += 1
        running = running[~ends_junction_step(sub, sub_lost)]
    return rewards, life_lost, ticks


@functools.cache
def _action_mask_of_node() -> np.ndarray:
    masks = np.ones((maze().n_nodes + 1, 5), dtype=np.int8)
    masks[:, :4] = maze().neighbour[:, :4] >= 0
    masks.flags.writeable = False
    return masks


def action_masks(s: GameState) -> np.ndarray:
    """``(n, 5)`` int8: which of UP, RIGHT, DOWN, LEFT lead somewhere; NEUTRAL always 1."""
    return _action_mask_of_node()[s.pacman]
