"""Acrobot, as the PolicyBoost authors ran it (``Acrobot-PB-v0``).

## Description
Two links hang from a pivot; the agent applies a torque at the joint between them
and must swing the tip above a line one link length above the pivot. RL-Library
semantics, as in the authors' experiments (spec: ``shared/specs/classic-domains.md``).

## Action space
``Discrete(3)``: torque τ = a - 1 in {-1, 0, +1} on the middle joint.

## Observation space
``Box([-π, -π, -4π, -9π], [π, π, 4π, 9π], (4,), float64)``: θ1, θ2, θ1_dot,
θ2_dot, raw (θ1 = 0 hangs down; θ2 is relative to link 1).

## Starting state
Each of the four ~ U(-0.5, 0.5). With ``fixed_start=True`` one start state is drawn
per seed and reused by every episode (the authors' protocol, see :mod:`pb_envs.classic`).

## Dynamics
m1 = m2 = 1, l1 = l2 = 1, lc1 = lc2 = 0.5, I1 = I2 = 1, g = 9.8. One step is 4
sub-steps of dt = 0.05 (0.2 s per decision); each sub-step:

    d1 = m1·lc1² + m2·(l1² + lc2² + 2·l1·lc2·cos θ2) + I1 + I2
    d2 = m2·(lc2² + l1·lc2·cos θ2) + I2
    φ2 = m2·lc2·g·cos(θ1 + θ2 - π/2)
    φ1 = -m2·l1·lc2·θ2_dot²·sin θ2 ± 2·m2·l1·lc2·θ1_dot·θ2_dot·sin θ2
         + (m1·lc1 + m2·l1)·g·cos(θ1 - π/2) + φ2
    θ2_ddot = (τ + (d2/d1)·φ1 - m2·l1·lc2·θ1_dot²·sin θ2 - φ2) / (m2·lc2² + I2 - d2²/d1)
    θ1_ddot = -(d2·θ2_ddot + φ1) / d1
    θ1_dot += θ1_ddot·dt; θ2_dot += θ2_ddot·dt; θ1 += θ1_dot·dt; θ2 += θ2_dot·dt

The ± is ``+`` with ``dynamics="authors"`` (the default, the authors' simulator)
and ``-`` with ``dynamics="book"`` (Sutton & Barto). After the sub-steps θ1_dot is
clipped to ±4π and θ2_dot to ±9π; if |θ2| > π then θ2 = sign(θ2)·π and θ2_dot = 0,
and the same for θ1: angles are clamped, not wrapped.

## Reward
-1 for every step, +1 on the step that reaches the goal.

## Episode end
Terminated when the tip height -(l1·cos θ1 + l2·cos(θ1 + θ2)) > 1; truncated after
``HORIZON`` = 2000 steps (``max_episode_steps`` of the registration). A step after a
termination is refused until ``reset``, in one line that changes nothing
(:mod:`pb_envs.stepping`); the truncation is ``TimeLimit``'s, which the env does not see.

Scored by steps to goal: ``metadata["episode_scoring"]`` is
:data:`pb_core.scoring.STEPS_TO_GOAL`. Every termination is the tip above the line, the goal;
an episode scores its number of steps, the horizon if it was truncated first
(lower is better).

## Differences from Gymnasium's ``Acrobot-v1``
Gymnasium integrates the book's dynamics with RK4 over one 0.2 s step, wraps the
angles, observes (cos θ1, sin θ1, cos θ2, sin θ2, θ1_dot, θ2_dot), starts from
U(-0.1, 0.1), rewards 0 at the goal and truncates at 500 steps. Here: the authors'
semi-implicit Euler with 4 sub-steps, clamped angles, raw observations, U(-0.5, 0.5)
starts, +1 at the goal, 2000 steps.

## Vector env
``gymnasium.make_vec(id, num_envs)`` returns the native :class:`AcrobotVectorEnv`:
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

LINK_MASS_1 = LINK_MASS_2 = 1.0
LINK_LENGTH_1 = LINK_LENGTH_2 = 1.0
LINK_COM_1 = LINK_COM_2 = 0.5
LINK_MOI_1 = LINK_MOI_2 = 1.0
GRAVITY = 9.8
DT = 0.05
SUBSTEPS = 4
MAX_VEL_1 = 4 * np.pi
MAX_VEL_2 = 9 * np.pi
GOAL_HEIGHT = 1.0
DYNAMICS_VARIANTS = ("authors", "book")
# The authors' horizon: the registration's max_episode_steps and the vector env's default.
HORIZON = 2000


class AcrobotDynamics(BatchedDynamics):
    """The batched equations of the module docstring.

    ``variant="authors"`` has ``+2·m2·l1·lc2·θ1_dot·θ2_dot·sin θ2`` in φ1, as the
    authors' simulator; ``variant="book"`` has ``-2`` there, as Sutton & Barto.

    The transition is :func:`acrobot_transition`, compiled by numba (a runtime dependency
    for this): the four semi-implicit Euler sub-steps are about 200 arithmetic operations,
    which written as numpy operations on a batch cost about a microsecond each at the
    learners' batch sizes, more than Gymnasium's whole ``Acrobot-v1`` step per row. One
    compiled loop over the rows does them all in one call.
    """

    observation_space = spaces.Box(
        np.array([-np.pi, -np.pi, -MAX_VEL_1, -MAX_VEL_2]),
        np.array([np.pi, np.pi, MAX_VEL_1, MAX_VEL_2]),
        dtype=np.float64,
    )
    action_space = spaces.Discrete(3)
    screen_size = (500, 500)

    def __init__(self, variant: str = "authors"):
        if variant not in DYNAMICS_VARIANTS:
            raise ValueError(
                f"invalid dynamics {variant!r}: expected one of {', '.join(DYNAMICS_VARIANTS)}"
            )
        self.variant = variant
        self.coupling_sign = 2.0 if variant == "authors" else -2.0

    def sample_starts(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return rng.uniform(-0.5, 0.5, size=(n, 4))

    def transition(
        self,
        states: np.ndarray,
        actions: np.ndarray,
        rng: np.random.Generator,
        skipped: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return acrobot_transition(states, actions, self.coupling_sign, skipped)

    def draw(self, surface: Any, state: np.ndarray) -> None:
        from pb_envs.rendering import import_pygame

        pygame = import_pygame()
        size = self.screen_size[0]
        scale = size / 5.0
        origin = np.array([size / 2, size / 2])
        theta1, theta2 = float(state[0]), float(state[1])
        # θ = 0 hangs straight down; screen y grows downwards.
        elbow = origin + scale * LINK_LENGTH_1 * np.array([np.sin(theta1), np.cos(theta1)])
        tip = elbow + scale * LINK_LENGTH_2 * np.array(
            [np.sin(theta1 + theta2), np.cos(theta1 + theta2)]
        )
        surface.fill((255, 255, 255))
        goal_y = origin[1] - scale * GOAL_HEIGHT
        pygame.draw.line(surface, (0, 0, 0), (0, goal_y), (size, goal_y), 1)
        for start, end in ((origin, elbow), (elbow, tip)):
            pygame.draw.line(surface, (0, 204, 204), start, end, 10)
            pygame.draw.circle(surface, (204, 204, 0), start, 6)
        pygame.draw.circle(surface, (204, 0, 0), tip, 5)


@numba.njit(cache=True)
def tip_height(theta1: np.ndarray | float, theta2: np.ndarray | float) -> np.ndarray | float:
    """Height of the tip above the pivot: -(l1·cos θ1 + l2·cos(θ1 + θ2)), of floats or arrays."""
    return -(LINK_LENGTH_1 * np.cos(theta1) + LINK_LENGTH_2 * np.cos(theta1 + theta2))


@numba.njit(cache=True)
def acrobot_transition(
    states: np.ndarray, actions: np.ndarray, coupling_sign: float, skipped: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One step of every row not ``skipped``: the sub-steps, clips, clamps, goal test and
    reward (a skipped row: :meth:`BatchedDynamics.transition`).

    The equations of the module docstring, each evaluated as written there, left to
    right (the order the hand-checked test steps follow).
    """
    m1, m2, l1, lc1, lc2 = LINK_MASS_1, LINK_MASS_2, LINK_LENGTH_1, LINK_COM_1, LINK_COM_2
    i1, i2, g = LINK_MOI_1, LINK_MOI_2, GRAVITY
    next_states = np.empty_like(states)
    rewards = np.empty(len(states))
    terminated = np.empty(len(states), dtype=np.bool_)
    for row in range(len(states)):
        if skipped is not None and skipped[row]:
            next_states[row] = states[row]
            rewards[row] = 0.0
            terminated[row] = False
            continue
        theta1, theta2 = states[row, 0], states[row, 1]
        dtheta1, dtheta2 = states[row, 2], states[row, 3]
        torque = actions[row] - 1.0
        for _ in range(SUBSTEPS):
            cos2, sin2 = np.cos(theta2), np.sin(theta2)
            d1 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * cos2) + i1 + i2
            d2 = m2 * (lc2**2 + l1 * lc2 * cos2) + i2
            phi2 = m2 * lc2 * g * np.cos(theta1 + theta2 - np.pi / 2)
            phi1 = (
                -m2 * l1 * lc2 * dtheta2**2 * sin2
                + coupling_sign * m2 * l1 * lc2 * dtheta1 * dtheta2 * sin2
                + (m1 * lc1 + m2 * l1) * g * np.cos(theta1 - np.pi / 2)
                + phi2
            )
            ddtheta2 = (
                torque + d2 / d1 * phi1 - m2 * l1 * lc2 * dtheta1**2 * sin2 - phi2
            ) / (m2 * lc2**2 + i2 - d2**2 / d1)
            ddtheta1 = -(d2 * ddtheta2 + phi1) / d1
            # Semi-implicit Euler: velocities first, then angles with the new velocities.
            dtheta1 = dtheta1 + ddtheta1 * DT
            dtheta2 = dtheta2 + ddtheta2 * DT
            theta1 = theta1 + dtheta1 * DT
            theta2 = theta2 + dtheta2 * DT
        dtheta1 = min(max(dtheta1, -MAX_VEL_1), MAX_VEL_1)
        dtheta2 = min(max(dtheta2, -MAX_VEL_2), MAX_VEL_2)
        # Angles are clamped at ±π with their velocity zeroed, not wrapped.
        if abs(theta2) > np.pi:
            theta2 = np.sign(theta2) * np.pi
            dtheta2 = 0.0
        if abs(theta1) > np.pi:
            theta1 = np.sign(theta1) * np.pi
            dtheta1 = 0.0
        next_states[row, 0] = theta1
        next_states[row, 1] = theta2
        next_states[row, 2] = dtheta1
        next_states[row, 3] = dtheta2
        terminated[row] = tip_height(theta1, theta2) > GOAL_HEIGHT
        rewards[row] = terminated[row] * 2.0 - 1.0
    return next_states, rewards, terminated


class AcrobotEnv(ClassicEnv):
    """Acrobot (``Acrobot-PB-v0``); the manual is the module docstring."""

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["human", "rgb_array"],
        "render_fps": 15,
        "episode_scoring": AcrobotDynamics.episode_scoring,
    }

    def __init__(
        self, render_mode: str | None = None, fixed_start: bool = False, dynamics: str = "authors"
    ):
        super().__init__(
            AcrobotDynamics(dynamics), render_mode=render_mode, fixed_start=fixed_start
        )


class AcrobotVectorEnv(ClassicVectorEnv):
    """``num_envs`` Acrobots stepped together; the manual is the module docstring."""

    metadata: ClassVar[dict[str, Any]] = {
        **ClassicVectorEnv.metadata,
        "render_fps": 15,
        "episode_scoring": AcrobotDynamics.episode_scoring,
    }

    def __init__(
        self,
        num_envs: int = 1,
        max_episode_steps: int = HORIZON,
        render_mode: str | None = None,
        fixed_start: bool = False,
        dynamics: str = "authors",
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
    ):
        super().__init__(
            AcrobotDynamics(dynamics), num_envs, max_episode_steps,
            render_mode=render_mode, fixed_start=fixed_start, autoreset_mode=autoreset_mode,
        )
