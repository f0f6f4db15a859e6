"""Helicopter hovering, as in the PolicyBoost authors' experiments (``HelicopterHover-PB-v0``).

## Description
Keep a simulated helicopter hovering at the origin for 6000 steps (10 minutes of
flight). The simulator of the RL-Competition 2008/2009 helicopter-hovering domain, a
model of a Stanford autonomous helicopter near hover learned by Abbeel, Ganapathi &
Ng (2006), in the semantics of the RL-Library Java version the authors used (paper
section 4.3; spec: ``shared/specs/helicopter.md``).

## Action space
``Box(-1, 1, (4,), float64)``: a0 aileron (roll), a1 elevator (pitch), a2 rudder
(yaw), a3 collective (up/down). An action outside [-1, 1] is clipped into it, as the
original simulator did (the envs accept any finite real array of shape (4,); a wrong
shape, NaN or ±inf is a one-line ``ValueError`` that changes nothing). The state
keeps the clipped action for the rendering.

## Observation space
``Box((12,), float64)``, in this order, each clipped to its bound: u, v, w, the
velocity in the body frame R(Q)ᵀv (±5 m/s); x, y, z, the position error in the body
frame R(Q)ᵀp (±20 m); p, q, r, the angular rates (±12.566 rad/s, the original's
4·3.1415); qx, qy, qz, the quaternion's vector part (±1). Velocity first, then
position: the RL-Library order (RLPy swaps them, and re-signs some). qw and the
noise are hidden: the observation is not Markov.

## Starting state
At rest at the origin, level: v = p = ω = 0, Q = (0, 0, 0, 1), noise n = 0, k = 0.
The start is deterministic, so ``fixed_start`` (accepted, as by every env: see
:mod:`pb_envs.classic`) changes nothing, and a reset draws no random number.

## Dynamics
State: world-frame (north-east-down, z down) velocity v and position p, body angular
rates ω = (p, q, r), the unit quaternion Q = (qx, qy, qz, qw) (scalar last, Hamilton
product; R(Q)x = vec(Q ⊗ (x, 0) ⊗ Q*) turns a body vector into the world frame), a
hidden noise n (one per u, v, w, p, q, r) and the step counter k. Once per step,
before the sub-steps, with ε_i ~ N(0, 1) from the env's generator (six per step,
in the order u, v, w, p, q, r)::

    n_i ← 0.8·n_i + 0.2·2·σ_i·noise_scale·ε_i,  σ = (0.1941, 0.2975, 0.6058,
                                                     0.1508, 0.2492, 0.0734)

then 10 explicit Euler sub-steps of dt = 0.01 s (0.1 s per step), each in this order::

    1. p ← p + dt·v
    2. u_b = R(Q)ᵀv,  W_b = R(Q)ᵀW
    3. f = (-0.18·(u_b,x + W_b,x) + n1,
            -0.43·(u_b,y + W_b,y) - 0.54 + n2,
            -0.49·u_b,z - 42.15·a3 + n3)
    4. v ← v + dt·(R(Q)f + (0, 0, 9.81))
    5. Q ← Q ⊗ δQ(dt·ω):  θ = dt·ω, φ = |θ|,
       δQ = (sin(φ/2)·θ/φ, cos(φ/2)) if φ >= 1e-4 else (θ/2, sqrt(1 - |θ/2|²));
       no renormalisation (Q stays unit to rounding)
    6. ω ← ω + dt·(-(12.78, 10.12, 8.16)·ω + (33.04·a0, -33.32·a1, 70.54·a2)
                   + (n4, n5, n6))
    7. crash check (below)

then k ← k + 1. W is the wind, 0 by default (``wind``, below).

## Reward
Not crashed: -(|v|² + |p|² + |ω|² + qx² + qy² + qz²) of the world-frame state after
the step. On a crash: -1748.7801·(6000 - k), the worst per-step reward (3·20² +
3·12.566² + 3·5² + (1 - cos²15°)) for every step the crash leaves. The step on which
k reaches 6000 is terminal in the original and gets that same formula: its reward is
0, not the quadratic cost. (Only with a ``max_episode_steps`` above 6000 do steps
with k > 6000 exist: they are past the original's episode and are rewarded 0 too.)

## Episode end
Terminated on a crash: after any sub-step, |pN| > 20 or |pE| > 20 (the original never
tests the altitude pD, and neither does this env), any |v component| > 5, any
|rate| > 12.566, or |qw| < cos 15° (a rotation of more than 30° from level, yaw
included). A crash sticks; the step's remaining sub-steps still run. Truncated after
``HORIZON`` = 6000 steps (``max_episode_steps`` of the registration; the vector
env's clock). A step after a crash is refused until ``reset``, in one line that
changes nothing (:mod:`pb_envs.stepping`); the truncation is ``TimeLimit``'s, which
the env does not see.

Scored by hovering steps: ``metadata["episode_scoring"]`` is
:data:`pb_core.scoring.HOVERING_STEPS`: an episode scores its steps until it ended,
at most 6000 (higher is better). A crash is a termination, not a goal.

## Info
``info["hovering_steps"]``: the steps taken so far that began in flight (the crash
step included), which is the episode's score. On the crashing step,
``info["crash"]``: the first limit crossed (the earliest sub-step's, and within it
the first in the order above): ``"position pN"``, ``"position pE"``,
``"velocity vN"``, ``"velocity vE"``, ``"velocity vD"``, ``"rate p"``,
``"rate q"``, ``"rate r"`` or ``"attitude qw"``. The vector env's info holds them
as arrays with their masks (``_hovering_steps``, every row; ``_crash``, the rows
that crashed at this step: the others hold None).

## Arguments
- ``noise_scale`` (1.0): a finite number >= 0 multiplying σ; 0 turns the noise off,
  and then no random number is ever drawn (the runs are deterministic whatever the
  seed).
- ``wind`` (None: no wind): ``(w0, w1)``, two numbers in [-1, 1], for the
  competition's constant wind W = 5·(w0, w1, 0) m/s (north, east).
- ``fixed_start`` (False), ``render_mode`` (None, ``"human"`` or ``"rgb_array"``).

## Rendering
The position from above (north up, east right) and from the side (north right,
altitude up), each ±20 m with the crash limits in red; an attitude indicator (roll
and pitch) with a heading tape; the four controls as bars from -1 to 1; the step,
the hovering steps, and the crash cause once crashed (:mod:`pb_envs.helicopter_render`).
10 frames per second (0.1 s of flight per step) in ``human`` mode.

## Differences from other versions
RLPy's port halves the noise, uses a velocity limit of 10, reorders and re-signs the
observation, leaves qz out of the reward and discretises the actions; other Java
ports (RLPark, RLLib) integrate with a 10 times too large time step. This env follows
the RL-Library version. Gymnasium has no helicopter.

## Vector env
``gymnasium.make_vec(id, num_envs)`` returns the native :class:`HelicopterHoverVectorEnv`:
every row follows these equations and, with the same seed, ``num_envs=1``
reproduces this env. Its ``autoreset_mode`` is ``AutoresetMode.NEXT_STEP`` (the
default) or ``AutoresetMode.DISABLED`` (an ended row freezes until
``reset(options={"reset_mask": mask})`` restarts it), as
:class:`pb_envs.classic.ClassicVectorEnv` documents.

## Version history
- v0: first version, the RL-Library semantics; a step after a crash is refused.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numba
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode

from pb_core.scoring import HOVERING_STEPS
from pb_envs.classic import BatchedDynamics, ClassicEnv, ClassicVectorEnv

# The RL-Library simulator's constants (spec: shared/specs/helicopter.md).
LINEAR_DRAG = (0.18, 0.43, 0.49)  # on body u, v, w
ANGULAR_DRAG = (12.78, 10.12, 8.16)  # on p, q, r
ROLL_GAIN, PITCH_GAIN, YAW_GAIN, COLLECTIVE_GAIN = 33.04, -33.32, 70.54, -42.15
TAIL_ROTOR_FORCE = -0.54  # on body y
GRAVITY = 9.81
NOISE_STD = np.array([0.1941, 0.2975, 0.6058, 0.1508, 0.2492, 0.0734])  # u, v, w, p, q, r
NOISE_MEMORY = 0.8
NOISE_MULTIPLIER = 2.0
DT = 0.01
SUBSTEPS = 10
WIND_SPEED = 5.0
MAX_POSITION = 20.0
MAX_VELOCITY = 5.0
MAX_RATE = 4 * 3.1415  # the original's 2·3.1415·2, not 4π
MAX_QUATERNION = 1.0
MIN_QW = math.cos(30.0 / 2.0 * math.pi / 180.0)
# The worst per-step reward, charged for every step a crash leaves: 1748.7801.
CRASH_STEP_COST = (
    3 * MAX_POSITION**2 + 3 * MAX_RATE**2 + 3 * MAX_VELOCITY**2 + (1 - MIN_QW**2)
)
# The original's episode length: the registration's max_episode_steps and the vector
# env's default.
HORIZON = 6000

# State columns: v (3), p (3), ω (3), Q (4, scalar last), noise n (6), then what the
# spec's physical state lacks: STEP (k), CRASH (0 in flight, else 1 + the index in
# CRASH_CAUSES of the first limit crossed), HOVERED (the steps begun in flight) and
# ACTION (4: the last action as clipped, for the rendering).
VELOCITY, POSITION, RATE, QUATERNION, NOISE = 0, 3, 6, 9, 13
STEP, CRASH, HOVERED, ACTION = 19, 20, 21, 22
STATE_SIZE = 26

CRASH_CAUSES = (
    "position pN", "position pE",
    "velocity vN", "velocity vE", "velocity vD",
    "rate p", "rate q", "rate r",
    "attitude qw",
)
"""The limits a crash can cross, in the order they are tested: ``info["crash"]`` names the
first one crossed (the first sub-step's, and in it the first of this order)."""
_CRASH_NAMES = np.array([None, *CRASH_CAUSES], dtype=object)

OBSERVATION_BOUNDS = np.array(
    [MAX_VELOCITY] * 3 + [MAX_POSITION] * 3 + [MAX_RATE] * 3 + [MAX_QUATERNION] * 3
)


def checked_noise_scale(noise_scale: Any) -> float:
    """A finite real number >= 0, or the one-line error."""
    ok = isinstance(noise_scale, int | float | np.integer | np.floating)
    ok = ok and not isinstance(noise_scale, bool) and math.isfinite(noise_scale)
    if not (ok and noise_scale >= 0):
        raise ValueError(f"invalid noise_scale {noise_scale!r}: expected a finite number >= 0")
    return float(noise_scale)


def checked_wind(wind: Any) -> np.ndarray:
    """The world-frame wind W = 5·(w0, w1, 0) of ``wind=(w0, w1)``; None is no wind."""
    if wind is None:
        return np.zeros(3)
    try:
        values = np.asarray(wind)
    except (TypeError, ValueError):
        values = np.asarray(None)
    # NaN fails the bound test too.
    if not (
        values.shape == (2,)
        and values.dtype.kind in "iuf"
        and bool((np.abs(values.astype(np.float64)) <= 1.0).all())
    ):
        raise ValueError(
            f"invalid wind {wind!r}: expected None or (w0, w1), two numbers in [-1, 1]"
        )
    return np.array([WIND_SPEED * float(values[0]), WIND_SPEED * float(values[1]), 0.0])


class HelicopterDynamics(BatchedDynamics):
    """The batched equations of the module docstring.

    The transition is :func:`helicopter_transition`, compiled by numba (a runtime
    dependency for this, see :mod:`pb_envs.classic`): ten Euler sub-steps of quaternion
    algebra are several hundred arithmetic operations per row, which one compiled loop
    over the rows does in one call. Its noise ε is drawn by numpy from the env's
    generator before the call, six standard normals per simulated row (u, v, w, p, q, r)
    in row order. A state row is laid out as the column constants above it say.
    """

    observation_space = spaces.Box(-OBSERVATION_BOUNDS, OBSERVATION_BOUNDS, dtype=np.float64)
    action_space = spaces.Box(-1.0, 1.0, (4,), np.float64)
    clips_actions = True
    episode_scoring = HOVERING_STEPS
    screen_size = (900, 570)

    def __init__(self, noise_scale: float = 1.0, wind: Any = None):
        self.noise_scale = checked_noise_scale(noise_scale)
        self.wind = checked_wind(wind)
        self.noise_gain = (1.0 - NOISE_MEMORY) * NOISE_MULTIPLIER * NOISE_STD * self.noise_scale

    def sample_starts(self, rng: np.random.Generator, n: int) -> np.ndarray:
        # Deterministic: at rest at the origin, level, noise 0, k = 0. Draws nothing.
        starts = np.zeros((n, STATE_SIZE))
        starts[:, QUATERNION + 3] = 1.0
        return starts

    def transition(
        self,
        states: np.ndarray,
        actions: np.ndarray,
        rng: np.random.Generator,
        skipped: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        simulated = len(actions) if skipped is None else len(actions) - np.count_nonzero(skipped)
        if self.noise_scale > 0.0:
            shocks = rng.standard_normal((simulated, 6))
        else:
            # Noise off: nothing is drawn, and the noise only decays from where it was.
            shocks = np.zeros((simulated, 6))
        return helicopter_transition(
            states, actions, shocks, self.noise_gain, self.wind, skipped
        )

    def observe(self, states: np.ndarray) -> np.ndarray:
        return helicopter_observations(states)

    def infos(
        self, states: np.ndarray, terminated: np.ndarray
    ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        hovering = states[:, HOVERED].astype(np.int64)
        infos = {"hovering_steps": (hovering, np.ones(len(states), dtype=np.bool_))}
        if terminated.any():
            crash = np.where(terminated, states[:, CRASH], 0.0).astype(np.int64)
            infos["crash"] = (_CRASH_NAMES[crash], terminated.copy())
        return infos

    def draw(self, surface: Any, state: np.ndarray) -> None:
        # Imported here: the drawing reads this module's state layout (and an env that
        # never renders never loads it).
        from pb_envs.helicopter_render import draw_helicopter

        draw_helicopter(surface, state)


@numba.njit(cache=True)
def rotation(qx: float, qy: float, qz: float, qw: float) -> tuple[float, ...]:
    """R(Q), row by row: the matrix of x ↦ vec(Q ⊗ (x, 0) ⊗ Q*) (Hamilton product, scalar
    last), which turns a body vector into the world frame. Its transpose is the matrix of
    x ↦ vec(Q* ⊗ (x, 0) ⊗ Q), world to body.

    Exact for any Q, unit or not: the sandwich product is (qw² - |q|²)·x + 2(q·x)·q +
    2qw·(q × x), which these entries write out. Built once per sub-step, it serves both
    rotations of the sub-step for fewer operations than the quaternion products, whose
    results it equals up to rounding (about 1e-16).
    """
    xx, yy, zz, ww = qx * qx, qy * qy, qz * qz, qw * qw
    xy, xz, yz = qx * qy, qx * qz, qy * qz
    wx, wy, wz = qw * qx, qw * qy, qw * qz
    return (
        ww + xx - yy - zz, 2.0 * (xy - wz), 2.0 * (xz + wy),
        2.0 * (xy + wz), ww - xx + yy - zz, 2.0 * (yz - wx),
        2.0 * (xz - wy), 2.0 * (yz + wx), ww - xx - yy + zz,
    )


@numba.njit(cache=True)
def first_crossed_limit(
    p_n: float, p_e: float, v_n: float, v_e: float, v_d: float,
    w_p: float, w_q: float, w_r: float, qw: float,
) -> int:
    """0 if the world-frame state is inside every limit, else 1 + the index in
    :data:`CRASH_CAUSES` of the first limit it crosses (no altitude limit: the original
    has none)."""
    if abs(p_n) > MAX_POSITION:
        return 1
    if abs(p_e) > MAX_POSITION:
        return 2
    if abs(v_n) > MAX_VELOCITY:
        return 3
    if abs(v_e) > MAX_VELOCITY:
        return 4
    if abs(v_d) > MAX_VELOCITY:
        return 5
    if abs(w_p) > MAX_RATE:
        return 6
    if abs(w_q) > MAX_RATE:
        return 7
    if abs(w_r) > MAX_RATE:
        return 8
    if abs(qw) < MIN_QW:
        return 9
    return 0


@numba.njit(cache=True)
def helicopter_transition(
    states: np.ndarray,
    actions: np.ndarray,
    shocks: np.ndarray,
    noise_gain: np.ndarray,
    wind: np.ndarray,
    skipped: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One step of every row not ``skipped``, the k-th of them taking the six standard
    normals ``shocks[k]``: the noise update, the ten sub-steps with their crash checks, and
    the reward of the module docstring (a skipped row: :meth:`BatchedDynamics.transition`).
    ``noise_gain`` is 0.2·2·σ·noise_scale, ``wind`` the world-frame W.

    The sub-steps follow the spec's order and each formula is evaluated as written there,
    left to right.
    """
    next_states = states.copy()
    rewards = np.zeros(len(states))
    terminated = np.zeros(len(states), dtype=np.bool_)
    windy = wind[0] != 0.0 or wind[1] != 0.0 or wind[2] != 0.0
    draw = 0
    for row in range(len(states)):
        if skipped is not None and skipped[row]:
            continue
        state = next_states[row]
        a0 = min(max(actions[row, 0], -1.0), 1.0)
        a1 = min(max(actions[row, 1], -1.0), 1.0)
        a2 = min(max(actions[row, 2], -1.0), 1.0)
        a3 = min(max(actions[row, 3], -1.0), 1.0)
        for i in range(6):
            state[NOISE + i] = NOISE_MEMORY * state[NOISE + i] + noise_gain[i] * shocks[draw, i]
        draw += 1
        n1, n2, n3 = state[NOISE], state[NOISE + 1], state[NOISE + 2]
        n4, n5, n6 = state[NOISE + 3], state[NOISE + 4], state[NOISE + 5]
        v_n, v_e, v_d = state[VELOCITY], state[VELOCITY + 1], state[VELOCITY + 2]
        p_n, p_e, p_d = state[POSITION], state[POSITION + 1], state[POSITION + 2]
        w_p, w_q, w_r = state[RATE], state[RATE + 1], state[RATE + 2]
        qx, qy, qz = state[QUATERNION], state[QUATERNION + 1], state[QUATERNION + 2]
        qw = state[QUATERNION + 3]
        crash = int(state[CRASH])
        began_in_flight = crash == 0
        for _ in range(SUBSTEPS):
            # 1. position, with the velocity from before this sub-step
            p_n += DT * v_n
            p_e += DT * v_e
            p_d += DT * v_d
            # 2. body velocity and body wind, R(Q)ᵀv and R(Q)ᵀW
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = rotation(qx, qy, qz, qw)
            u_x = r00 * v_n + r10 * v_e + r20 * v_d
            u_y = r01 * v_n + r11 * v_e + r21 * v_d
            u_z = r02 * v_n + r12 * v_e + r22 * v_d
            wb_x = wb_y = 0.0
            if windy:
                wb_x = r00 * wind[0] + r10 * wind[1] + r20 * wind[2]
                wb_y = r01 * wind[0] + r11 * wind[1] + r21 * wind[2]
            # 3. body force (per unit mass)
            f_x = -LINEAR_DRAG[0] * (u_x + wb_x) + n1
            f_y = -LINEAR_DRAG[1] * (u_y + wb_y) + TAIL_ROTOR_FORCE + n2
            f_z = -LINEAR_DRAG[2] * u_z + COLLECTIVE_GAIN * a3 + n3
            # 4. velocity, with R(Q)f
            v_n += DT * (r00 * f_x + r01 * f_y + r02 * f_z)
            v_e += DT * (r10 * f_x + r11 * f_y + r12 * f_z)
            v_d += DT * ((r20 * f_x + r21 * f_y + r22 * f_z) + GRAVITY)
            # 5. orientation Q ⊗ δQ(dt·ω), with ω from before step 6; not renormalised
            t_x, t_y, t_z = DT * w_p, DT * w_q, DT * w_r
            angle = math.sqrt(t_x * t_x + t_y * t_y + t_z * t_z)
            if angle < 1e-4:
                d_x, d_y, d_z = t_x / 2.0, t_y / 2.0, t_z / 2.0
                d_w = math.sqrt(1.0 - (d_x * d_x + d_y * d_y + d_z * d_z))
            else:
                half_sine = math.sin(angle / 2.0)
                d_x = half_sine * (t_x / angle)
                d_y = half_sine * (t_y / angle)
                d_z = half_sine * (t_z / angle)
                d_w = math.cos(angle / 2.0)
            qx, qy, qz, qw = (
                qw * d_x + qx * d_w + qy * d_z - qz * d_y,
                qw * d_y - qx * d_z + qy * d_w + qz * d_x,
                qw * d_z + qx * d_y - qy * d_x + qz * d_w,
                qw * d_w - qx * d_x - qy * d_y - qz * d_z,
            )
            # 6. angular rates
            w_p += DT * (-ANGULAR_DRAG[0] * w_p + ROLL_GAIN * a0 + n4)
            w_q += DT * (-ANGULAR_DRAG[1] * w_q + PITCH_GAIN * a1 + n5)
            w_r += DT * (-ANGULAR_DRAG[2] * w_r + YAW_GAIN * a2 + n6)
            # 7. crash check; a crash sticks, the remaining sub-steps still run
            if crash == 0:
                crash = first_crossed_limit(p_n, p_e, v_n, v_e, v_d, w_p, w_q, w_r, qw)
        state[VELOCITY], state[VELOCITY + 1], state[VELOCITY + 2] = v_n, v_e, v_d
        state[POSITION], state[POSITION + 1], state[POSITION + 2] = p_n, p_e, p_d
        state[RATE], state[RATE + 1], state[RATE + 2] = w_p, w_q, w_r
        state[QUATERNION], state[QUATERNION + 1] = qx, qy
        state[QUATERNION + 2], state[QUATERNION + 3] = qz, qw
        step = state[STEP] + 1.0
        state[STEP] = step
        state[CRASH] = crash
        state[HOVERED] += 1.0 if began_in_flight else 0.0
        state[ACTION], state[ACTION + 1], state[ACTION + 2], state[ACTION + 3] = a0, a1, a2, a3
        terminated[row] = crash != 0
        remaining = HORIZON - step
        if crash != 0 or remaining <= 0:
            # The original's terminal reward: the worst per-step reward for every step
            # left, which is 0 on the step that reaches the horizon.
            rewards[row] = -CRASH_STEP_COST * max(remaining, 0.0)
        else:
            rewards[row] = -(
                v_n * v_n + v_e * v_e + v_d * v_d
                + p_n * p_n + p_e * p_e + p_d * p_d
                + w_p * w_p + w_q * w_q + w_r * w_r
                + qx * qx + qy * qy + qz * qz
            )
    return next_states, rewards, terminated


@numba.njit(cache=True)
def helicopter_observations(states: np.ndarray) -> np.ndarray:
    """The observations of a batch of states: body-frame velocity and position error,
    angular rates and the quaternion's vector part, each clipped to its bound."""
    observations = np.empty((len(states), 12))
    for row in range(len(states)):
        state = states[row]
        qx, qy, qz = state[QUATERNION], state[QUATERNION + 1], state[QUATERNION + 2]
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = rotation(qx, qy, qz, state[QUATERNION + 3])
        v_n, v_e, v_d = state[VELOCITY], state[VELOCITY + 1], state[VELOCITY + 2]
        p_n, p_e, p_d = state[POSITION], state[POSITION + 1], state[POSITION + 2]
        # R(Q)ᵀv and R(Q)ᵀp
        values = (
            r00 * v_n + r10 * v_e + r20 * v_d,
            r01 * v_n + r11 * v_e + r21 * v_d,
            r02 * v_n + r12 * v_e + r22 * v_d,
            r00 * p_n + r10 * p_e + r20 * p_d,
            r01 * p_n + r11 * p_e + r21 * p_d,
            r02 * p_n + r12 * p_e + r22 * p_d,
            state[RATE], state[RATE + 1], state[RATE + 2], qx, qy, qz,
        )
        for i in range(12):
            bound = OBSERVATION_BOUNDS[i]
            observations[row, i] = min(max(values[i], -bound), bound)
    return observations


class HelicopterHoverEnv(ClassicEnv):
    """Helicopter hovering (``HelicopterHover-PB-v0``); the manual is the module docstring."""

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["human", "rgb_array"],
        "render_fps": 10,
        "episode_scoring": HelicopterDynamics.episode_scoring,
    }

    def __init__(
        self,
        render_mode: str | None = None,
        fixed_start: bool = False,
        noise_scale: float = 1.0,
        wind: tuple[float, float] | None = None,
    ):
        super().__init__(
            HelicopterDynamics(noise_scale, wind), render_mode=render_mode, fixed_start=fixed_start
        )


class HelicopterHoverVectorEnv(ClassicVectorEnv):
    """``num_envs`` helicopters stepped together; the manual is the module docstring."""

    metadata: ClassVar[dict[str, Any]] = {
        **ClassicVectorEnv.metadata,
        "render_fps": 10,
        "episode_scoring": HelicopterDynamics.episode_scoring,
    }

    def __init__(
        self,
        num_envs: int = 1,
        max_episode_steps: int = HORIZON,
        render_mode: str | None = None,
        fixed_start: bool = False,
        noise_scale: float = 1.0,
        wind: tuple[float, float] | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
    ):
        super().__init__(
            HelicopterDynamics(noise_scale, wind), num_envs, max_episode_steps,
            render_mode=render_mode, fixed_start=fixed_start, autoreset_mode=autoreset_mode,
        )
