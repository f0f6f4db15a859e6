"""Mountain Car, as the PolicyBoost authors ran it (``MountainCar-PB-v0``).

## Description
An under-powered car sits in a valley between two hills and must reach the flag on
the right hill. Its engine cannot climb the slope directly: it has to swing back and
forth to build momentum. From Moore (1990), in the semantics of the RL-Library code
that the paper's experiments ran on (spec: ``shared/specs/classic-domains.md``).

## Action space
``Discrete(3)``: 0 = push left, 1 = no push, 2 = push right.

## Observation space
``Box([-1.2, -0.07], [0.6, 0.07], (2,), float64)``: position x and velocity v, raw
(no feature engineering, the paper's point). float64, so that the dynamics equal
Gymnasium's float64 internal state exactly.

## Starting state
x0 ~ U(-0.75, -0.25), v0 ~ U(-0.025, 0.025) (the authors' ``-0.5 + 0.5·(U - 0.5)``
and ``0.05·(U - 0.5)``). With ``fixed_start=True`` one start state is drawn per seed
and reused by every episode (the authors' protocol, see :mod:`pb_envs.classic`).

## Transition (in this order)
    v' = clip(v + (a - 1)·0.001 - 0.0025·cos(3x), -0.07, 0.07)
    x' = clip(x + v', -1.2, 0.6)
    if x' == -1.2 and v' < 0: v' = 0

## Reward
-1 for every step, +1 on the step that reaches the goal.

## Episode end
Terminated when x' >= 0.5; truncated after ``HORIZON`` = 2000 steps
(``max_episode_steps`` of the registration). A step after a termination is
refused until ``reset``, in one line that changes nothing (:mod:`pb_envs.stepping`);
the truncation is ``TimeLimit``'s, which the env does not see.

Scored by steps to goal: ``metadata["episode_scoring"]`` is
:data:`pb_core.scoring.STEPS_TO_GOAL`. Every termination is reaching the flag, the goal;
an episode scores its number of steps, the horizon if it was truncated first
(lower is better).

## Differences from Gymnasium's ``MountainCar-v0``
Same equations and constants (force 0.001, gravity 0.0025), so a test compares the
two step by step. Different: the start distribution (Gymnasium: x0 ~ U(-0.6, -0.4),
v0 = 0), the goal (Gymnasium also asks v >= 0, we do not), the goal reward (+1, not
-1), the horizon (2000, not 200) and the observation dtype (float64, not float32).

## Vector env
``gymnasium.make_vec(id, num_envs)`` returns the native :class:`MountainCarVectorEnv`:
every row follows these equations and, with the same seed, ``num_envs=1``
reproduces this env. Its ``autoreset_mode`` is ``AutoresetMode.NEXT_STEP`` (the
default) or ``AutoresetMode.DISABLED`` (an ended row freezes until
``reset(options={"reset_mask": mask})`` restarts it), as
:class:`pb_envs.classic.ClassicVectorEnv` documents.

## Version history
- v0: first version, the authors' semantics; a step after a termination is refused.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numba
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode

from pb_envs.classic import BatchedDynamics, ClassicEnv, ClassicVectorEnv

MIN_POSITION, MAX_POSITION = -1.2, 0.6
MAX_SPEED = 0.07
GOAL_POSITION = 0.5
FORCE, GRAVITY = 0.001, 0.0025
START_LOW = np.array([-0.75, -0.025])
START_HIGH = np.array([-0.25, 0.025])
# The authors' horizon: the registration's max_episode_steps and the vector env's default.
HORIZON = 2000


class MountainCarDynamics(BatchedDynamics):
    """The batched equations of the module docstring.

    The transition is :func:`mountain_car_transition`, compiled by numba (a runtime
    dependency for this): written as numpy operations, its dozen operations cost about a
    microsecond each at the learners' batch sizes; one compiled loop over the rows does
    them all in one call, in the operation order of Gymnasium's ``MountainCarEnv``.
    """

    observation_space = spaces.Box(
        np.array([MIN_POSITION, -MAX_SPEED]), np.array([MAX_POSITION, MAX_SPEED]), dtype=np.float64
    )
    action_space = spaces.Discrete(3)
    screen_size = (600, 400)

    def sample_starts(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return rng.uniform(START_LOW, START_HIGH, size=(n, 2))

    def transition(
        self,
        states: np.ndarray,
        actions: np.ndarray,
        rng: np.random.Generator,
        skipped: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return mountain_car_transition(states, actions, skipped)

    def draw(self, surface: Any, state: np.ndarray) -> None:
        from pb_envs.rendering import import_pygame

        pygame = import_pygame()
        width, height = self.screen_size
        scale = width / (MAX_POSITION - MIN_POSITION)

        def to_screen(x: float) -> tuple[float, float]:
            return (x - MIN_POSITION) * scale, height - 10 - _height(x) * scale

        surface.fill((255, 255, 255))
        xs = np.linspace(MIN_POSITION, MAX_POSITION, 120)
        pygame.draw.aalines(surface, (0, 0, 0), False, [to_screen(x) for x in xs])
        flag_x, flag_y = to_screen(GOAL_POSITION)
        pygame.draw.line(surface, (0, 0, 0), (flag_x, flag_y), (flag_x, flag_y - 50), 2)
        pygame.draw.polygon(
            surface, (204, 204, 0),
            [(flag_x, flag_y - 50), (flag_x, flag_y - 40), (flag_x + 25, flag_y - 45)],
        )
        position = float(state[0])
        angle = np.arctan(3 * 0.45 * np.cos(3 * position))
        # The slope's angle, turned for screen coordinates (y grows downwards).
        rotation = np.array([[np.cos(angle), np.sin(angle)], [-np.sin(angle), np.cos(angle)]])
        centre = np.array(to_screen(position))
        body = [(-20.0, 0.0), (-20.0, 16.0), (20.0, 16.0), (20.0, 0.0)]
        corners = [centre + rotation @ np.array([x, -(y + 6)]) for x, y in body]
        pygame.draw.polygon(surface, (0, 0, 0), [tuple(c) for c in corners])
        for wheel_x in (-12.0, 12.0):
            wheel = centre + rotation @ np.array([wheel_x, -6.0])
            pygame.draw.circle(surface, (128, 128, 128), wheel, 6)


def _height(x: np.ndarray | float) -> np.ndarray | float:
    """The hill's profile, the one Gymnasium draws (for rendering only)."""
    return np.sin(3 * x) * 0.45 + 0.55


@numba.njit(cache=True)
def mountain_car_transition(
    states: np.ndarray, actions: np.ndarray, skipped: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One step of every row not ``skipped``: the transition of :class:`MountainCarEnv`'s
    docstring (a skipped row: :meth:`BatchedDynamics.transition`).

    In the operation order of Gymnasium's ``MountainCarEnv.step``, so that the two
    agree bit for bit.
    """
    next_states = np.empty_like(states)
    rewards = np.empty(len(states))
    terminated = np.empty(len(states), dtype=np.bool_)
    for row in range(len(states)):
        if skipped is not None and skipped[row]:
            next_states[row] = states[row]
            rewards[row] = 0.0
            terminated[row] = False
            continue
        position, velocity = states[row, 0], states[row, 1]
        velocity = velocity + (actions[row] - 1) * FORCE + np.cos(3 * position) * (-GRAVITY)
        velocity = min(max(velocity, -MAX_SPEED), MAX_SPEED)
        position = min(max(position + velocity, MIN_POSITION), MAX_POSITION)
        if position == MIN_POSITION and velocity < 0:
            velocity = 0.0
        next_states[row, 0] = position
        next_states[row, 1] = velocity
        terminated[row] = position >= GOAL_POSITION
        rewards[row] = terminated[row] * 2.0 - 1.0
    return next_states, rewards, terminated


class MountainCarEnv(ClassicEnv):
    """Mountain Car (``MountainCar-PB-v0``); the manual is the module docstring."""

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["human", "rgb_array"],
        "render_fps": 30,
        "episode_scoring": MountainCarDynamics.episode_scoring,
    }

    def __init__(self, render_mode: str | None = None, fixed_start: bool = False):
        super().__init__(MountainCarDynamics(), render_mode=render_mode, fixed_start=fixed_start)


class MountainCarVectorEnv(ClassicVectorEnv):
    """``num_envs`` Mountain Cars stepped together; the manual is the module docstring."""

    metadata: ClassVar[dict[str, Any]] = {
        **ClassicVectorEnv.metadata,
        "render_fps": 30,
        "episode_scoring": MountainCarDynamics.episode_scoring,
    }

    def __init__(
        self,
        num_envs: int = 1,
        max_episode_steps: int = HORIZON,
        render_mode: str | None = None,
        fixed_start: bool = False,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
    ):
        super().__init__(
            MountainCarDynamics(), num_envs, max_episode_steps,
            render_mode=render_mode, fixed_start=fixed_start, autoreset_mode=autoreset_mode,
        )
