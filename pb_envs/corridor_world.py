"""Corridor World, as the PolicyBoost authors ran it (``CorridorWorld-PB-v0``).

## Description
A one-dimensional corridor [0, 10] with an exit at both ends; the agent starts near
the middle and must leave by either exit. From the NPPG paper (Kersting & Driessens
2008), as the PolicyBoost authors coded it (spec: ``shared/specs/classic-domains.md``).

## Action space
``Discrete(2)``: 0 = move left, 1 = move right.

## Observation space
``Box([-1], [11], (1,), float64)``: the position x. Every non-terminal position lies
in [0, 10]; the position of the exiting step can overshoot an end by the step's
noise, and is reported clipped to [-1, 11]. The clip binds only when the noise draw
exceeds 4σ on an exiting step (probability below 3.2e-5 per episode), changes only
that terminal observation, and the exit test uses the unclipped position.

## Starting state
x0 ~ U(4, 6). With ``fixed_start=True`` one start state is drawn per seed and reused
by every episode (the authors' protocol, see :mod:`pb_envs.classic`).

## Transition
    x' = x + 0.2·d + 0.2·ε,   d = -1 (left) or +1 (right),   ε ~ N(0, 1)

## Reward
-1 for every step that does not end the episode, 0 on the step that exits.

## Episode end
Terminated when x' <= 0 or x' >= 10; truncated after ``HORIZON`` = 200 steps
(``max_episode_steps`` of the registration). A step after a termination is
refused until ``reset``, in one line that changes nothing (:mod:`pb_envs.stepping`);
the truncation is ``TimeLimit``'s, which the env does not see.

Scored by steps to goal: ``metadata["episode_scoring"]`` is
:data:`pb_core.scoring.STEPS_TO_GOAL`. Every termination is an exit, the goal;
an episode scores its number of steps, the horizon if it was truncated first
(lower is better).

## Differences from other versions
Gymnasium has no Corridor World. The NPPG paper's corridor is the same task; this is
the authors' coding of it (their noise, start range and rewards).

## Vector env
``gymnasium.make_vec(id, num_envs)`` returns the native :class:`CorridorWorldVectorEnv`:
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

CORRIDOR_LENGTH = 10.0
STEP_SIZE = 0.2
NOISE_SCALE = 0.2
START_LOW, START_HIGH = 4.0, 6.0
OBSERVATION_LOW, OBSERVATION_HIGH = -1.0, 11.0
# The authors' horizon: the registration's max_episode_steps and the vector env's default.
HORIZON = 200


class CorridorWorldDynamics(BatchedDynamics):
    """The batched equations of the module docstring.

    The transition is :func:`corridor_transition`, compiled by numba (a runtime dependency
    for this, see :mod:`pb_envs.classic`); its noise ε is drawn by numpy from the env's
    generator before the call, one standard normal per simulated row in row order.
    """

    observation_space = spaces.Box(
        np.array([OBSERVATION_LOW]), np.array([OBSERVATION_HIGH]), dtype=np.float64
    )
    action_space = spaces.Discrete(2)
    screen_size = (600, 120)

    def sample_starts(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return rng.uniform(START_LOW, START_HIGH, size=(n, 1))

    def transition(
        self,
        states: np.ndarray,
        actions: np.ndarray,
        rng: np.random.Generator,
        skipped: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        simulated = len(actions) if skipped is None else len(actions) - np.count_nonzero(skipped)
        return corridor_transition(states, actions, rng.standard_normal(simulated), skipped)

    def observe(self, states: np.ndarray) -> np.ndarray:
        # minimum(maximum(...)) is np.clip without its Python-level overhead: the same values.
        return np.minimum(np.maximum(states, OBSERVATION_LOW), OBSERVATION_HIGH)

    def draw(self, surface: Any, state: np.ndarray) -> None:
        from pb_envs.rendering import import_pygame

        pygame = import_pygame()
        width, height = self.screen_size
        margin = 30
        scale = (width - 2 * margin) / CORRIDOR_LENGTH
        surface.fill((255, 255, 255))
        top, bottom = height // 2 - 20, height // 2 + 20
        pygame.draw.rect(surface, (220, 220, 220), (margin, top, width - 2 * margin, bottom - top))
        for exit_x in (margin, width - margin):
            pygame.draw.rect(surface, (0, 160, 0), (exit_x - 4, top - 10, 8, bottom - top + 20))
        x = margin + float(np.clip(state[0], 0.0, CORRIDOR_LENGTH)) * scale
        pygame.draw.circle(surface, (30, 60, 200), (x, height // 2), 12)


@numba.njit(cache=True)
def corridor_transition(
    states: np.ndarray, actions: np.ndarray, noise: np.ndarray, skipped: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One step of every row not ``skipped``, the k-th of them taking the standard normal
    draw ε = ``noise[k]``: the transition, exit test and reward of the module docstring
    (a skipped row: :meth:`BatchedDynamics.transition`)."""
    next_states = np.empty_like(states)
    rewards = np.empty(len(states))
    terminated = np.empty(len(states), dtype=np.bool_)
    draw = 0
    for row in range(len(states)):
        if skipped is not None and skipped[row]:
            next_states[row] = states[row]
            rewards[row] = 0.0
            terminated[row] = False
            continue
        direction = 2.0 * actions[row] - 1.0
        position = states[row, 0] + STEP_SIZE * direction + NOISE_SCALE * noise[draw]
        draw += 1
        next_states[row, 0] = position
        terminated[row] = position <= 0.0 or position >= CORRIDOR_LENGTH
        rewards[row] = 0.0 if terminated[row] else -1.0
    return next_states, rewards, terminated


class CorridorWorldEnv(ClassicEnv):
    """Corridor World (``CorridorWorld-PB-v0``); the manual is the module docstring."""

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["human", "rgb_array"],
        "render_fps": 15,
        "episode_scoring": CorridorWorldDynamics.episode_scoring,
    }

    def __init__(self, render_mode: str | None = None, fixed_start: bool = False):
        super().__init__(CorridorWorldDynamics(), render_mode=render_mode, fixed_start=fixed_start)


class CorridorWorldVectorEnv(ClassicVectorEnv):
    """``num_envs`` corridors stepped together; the manual is the module docstring."""

    metadata: ClassVar[dict[str, Any]] = {
        **ClassicVectorEnv.metadata,
        "render_fps": 15,
        "episode_scoring": CorridorWorldDynamics.episode_scoring,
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
            CorridorWorldDynamics(), num_envs, max_episode_steps,
            render_mode=render_mode, fixed_start=fixed_start, autoreset_mode=autoreset_mode,
        )
