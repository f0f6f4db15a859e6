"""The recorder's keys for each env: which key is which action, and what a person reads.

Keys are named as ``pygame.key.name`` names them, so this module needs no pygame. The
move keys of every env are the arrow keys and their WASD twins; the last move key
pressed stays the move until another is pressed (nobody presses a key on every tick).
An episode starts with the first move key, so the first action is always a choice.

| env | keys | actions |
|---|---|---|
| ``PacMan-PB-v0`` | Up/W, Right/D, Down/S, Left/A | 0 UP, 1 RIGHT, 2 DOWN, 3 LEFT |
| ``CorridorWorld-PB-v0`` | Left/A, Right/D | 0 move left, 1 move right |
| ``MountainCar-PB-v0`` | Left/A, Down/S, Right/D | 0 push left, 1 no push, 2 push right |
| ``Acrobot-PB-v0`` | Left/A, Down/S, Right/D | torque 0 = -1, 1 = 0, 2 = +1 |

The other keys, in every env: P pause / resume, + or = faster, - slower, Esc stop.
"""

from __future__ import annotations

from dataclasses import dataclass

import pb_envs


@dataclass(frozen=True)
class Controls:
    """The move keys of one env: ``keys`` (key name → action), ``action_names`` (for the
    overlay), ``help`` (the line of move keys the overlay shows) and ``default_fps``
    (steps per second; None: the env's ``render_fps``)."""

    keys: dict[str, int]
    action_names: tuple[str, ...]
    help: str
    default_fps: int | None = None


def _both(pairs: dict[str, int]) -> dict[str, int]:
    """Arrow keys and their WASD twins."""
    twins = {"up": "w", "right": "d", "down": "s", "left": "a"}
    return {**pairs, **{twins[key]: action for key, action in pairs.items()}}


PACMAN_FPS = 25
"""Ms. Pac-Man's default pace, ticks per second: the simulator's (a 40 ms delay per tick)."""

CONTROLS: dict[str, Controls] = {
    pb_envs.PACMAN_ID: Controls(
        _both({"up": 0, "right": 1, "down": 2, "left": 3}),
        ("UP", "RIGHT", "DOWN", "LEFT", "NEUTRAL"),
        "Arrows or WASD: move (the last key stays the move)",
        default_fps=PACMAN_FPS,
    ),
    "CorridorWorld-PB-v0": Controls(
        _both({"left": 0, "right": 1}), ("left", "right"), "Left/A: move left   Right/D: move right"
    ),
    "MountainCar-PB-v0": Controls(
        _both({"left": 0, "down": 1, "right": 2}),
        ("push left", "no push", "push right"),
        "Left/A: push left   Down/S: no push   Right/D: push right",
    ),
    "Acrobot-PB-v0": Controls(
        _both({"left": 0, "down": 1, "right": 2}),
        ("torque -1", "torque 0", "torque +1"),
        "Left/A: torque -1   Down/S: torque 0   Right/D: torque +1",
    ),
}

PAUSE_KEYS = ("p",)
FASTER_KEYS = ("+", "=", "[+]")
SLOWER_KEYS = ("-", "[-]")
STOP_KEYS = ("escape",)
COMMON_HELP = "P: pause   +/-: speed   Esc: stop"
