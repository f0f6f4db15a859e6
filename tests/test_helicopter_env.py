"""Helicopter Hover against its spec (shared/specs/helicopter.md): the test vector, a step
written out by hand, crashes and their penalty, the horizon, the hover controller, the
vector env, the keywords, info and rendering."""

from __future__ import annotations

import copy
import math
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode

import pb_envs
from agents.reference import CONTROLLER_ENVS, HelicopterHoverPolicy, RandomPolicy
from pb_bench.commands.cli import main
from pb_core.scoring import HOVERING_STEPS, scoring_of
from pb_envs import helicopter
from pb_envs.helicopter import (
    CRASH_CAUSES,
    CRASH_STEP_COST,
    HORIZON,
    POSITION,
    QUATERNION,
    RATE,
    STEP,
    VELOCITY,
    HelicopterHoverEnv,
    HelicopterHoverVectorEnv,
)

ENV_ID = pb_envs.HELICOPTER_ID
TEST_ACTION = np.array([0.1, -0.1, 0.05, 0.3])


def hover_actions(observations: np.ndarray) -> np.ndarray:
    return HelicopterHoverPolicy(gym.make_vec(ENV_ID, num_envs=1)).act(observations)


def placed(state_changes: dict[int, float], seed: int = 0, **kwargs) -> HelicopterHoverEnv:
    """An unwrapped env, reset with ``seed``, its start state changed at the given columns."""
    env = gym.make(ENV_ID, **kwargs).unwrapped
    env.reset(seed=seed)
    for column, value in state_changes.items():
        env.state[column] = value
    return env


# -- a step written out from the spec, in plain Python ---------------------------------


def hamilton(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def rotate(q, x):
    """R(Q)x, the vector part of Q ⊗ (x, 0) ⊗ Q*."""
    conjugate = (-q[0], -q[1], -q[2], q[3])
    return hamilton(hamilton(q, (*x, 0.0)), conjugate)[:3]


def unrotate(q, x):
    """R(Q)ᵀx, the vector part of Q* ⊗ (x, 0) ⊗ Q."""
    return rotate((-q[0], -q[1], -q[2], q[3]), x)


def step_by_hand(state, action, epsilon, wind=(0.0, 0.0, 0.0), noise_scale=1.0):
    """One environment step of the spec: (v, p, ω, Q, n) -> the same after it, and the
    observation, the reward (not crashed) and whether it crashed."""
    v, p, w, q, n = (list(x) for x in state)
    a = [min(max(x, -1.0), 1.0) for x in action]
    sigma = (0.1941, 0.2975, 0.6058, 0.1508, 0.2492, 0.0734)
    n = [0.8 * n[i] + 0.2 * 2 * sigma[i] * noise_scale * epsilon[i] for i in range(6)]
    dt = 0.01
    crashed = False
    for _ in range(10):
        p = [p[i] + dt * v[i] for i in range(3)]
        u = unrotate(q, v)
        wb = unrotate(q, wind)
        f = (
            -0.18 * (u[0] + wb[0]) + n[0],
            -0.43 * (u[1] + wb[1]) - 0.54 + n[1],
            -0.49 * u[2] - 42.15 * a[3] + n[2],
        )
        g = rotate(q, f)
        v = [v[0] + dt * g[0], v[1] + dt * g[1], v[2] + dt * (g[2] + 9.81)]
        theta = [dt * x for x in w]
        phi = math.sqrt(sum(x * x for x in theta))
        if phi >= 1e-4:
            delta = (*(math.sin(phi / 2) * x / phi for x in theta), math.cos(phi / 2))
        else:
            half = [x / 2 for x in theta]
            delta = (*half, math.sqrt(1 - sum(x * x for x in half)))
        q = hamilton(q, delta)
        w = [
            w[0] + dt * (-12.78 * w[0] + 33.04 * a[0] + n[3]),
            w[1] + dt * (-10.12 * w[1] - 33.32 * a[1] + n[4]),
            w[2] + dt * (-8.16 * w[2] + 70.54 * a[2] + n[5]),
        ]
        crashed = crashed or (
            max(abs(p[0]), abs(p[1])) > 20 or max(map(abs, v)) > 5
            or max(map(abs, w)) > 12.566 or abs(q[3]) < math.cos(math.radians(15))
        )
    observation = [*unrotate(q, v), *unrotate(q, p), *w, *q[:3]]
    cost = sum(x * x for x in (*v, *p, *w, *q[:3]))
    return (v, p, w, q, n), observation, -cost, crashed


def state_parts(state: np.ndarray):
    return (state[0:3], state[3:6], state[6:9], state[9:13], state[13:19])


def test_the_spec_test_vector_after_one_step():
    env = placed({}, noise_scale=0.0)
    observation, reward, terminated, truncated, info = env.step(TEST_ACTION)
    expected = [-0.001483, -0.051922, -0.276965, 0.000040, -0.002463, -0.012570,
                0.192662, 0.215969, 0.247714, 0.005389, 0.005791, 0.006433]
    np.testing.assert_allclose(observation, expected, rtol=0, atol=1e-6)
    assert env.state[QUATERNION + 3] == pytest.approx(0.99994802, abs=1e-8)
    assert -reward == pytest.approx(0.224799, abs=1e-6)
    assert (terminated, truncated, info) == (False, False, {"hovering_steps": 1})


@pytest.mark.parametrize("wind", [None, (0.6, -0.9)])
def test_steps_with_noise_follow_the_spec_written_out_by_hand(wind):
    seed = 5
    env = gym.make(ENV_ID, wind=wind).unwrapped
    observation, _ = env.reset(seed=seed)
    # reset(seed) seeds np_random as default_rng(seed) and draws nothing (the start is fixed).
    replica = np.random.default_rng(seed)
    world_wind = (0.0, 0.0, 0.0) if wind is None else (5 * wind[0], 5 * wind[1], 0.0)
    state = state_parts(env.state.copy())
    perturbation = np.random.default_rng(9)
    for step in range(1, 61):
        # Hover, pushed about, with an element out of bounds now and then (clipped).
        action = hover_actions(observation[None])[0] + perturbation.normal(0, 0.2, 4)
        action[step % 4] *= 1 + 5 * (step % 7 == 0)
        epsilon = replica.standard_normal(6)
        state, expected, cost, crashed = step_by_hand(state, action, epsilon, world_wind)
        observation, reward, terminated, _, _ = env.step(action)
        np.testing.assert_allclose(observation, np.clip(expected, -helicopter.OBSERVATION_BOUNDS,
                                                        helicopter.OBSERVATION_BOUNDS),
                                   rtol=0, atol=1e-10)
        np.testing.assert_allclose(np.concatenate(state), env.state[:19], rtol=0, atol=1e-10)
        assert terminated == crashed
        if not crashed:
            assert reward == pytest.approx(cost, rel=1e-12)
        else:
            assert reward == pytest.approx(-CRASH_STEP_COST * (HORIZON - step))
            break
    assert env.state[STEP] == step


# -- crashes, the penalty, the horizon -----------------------------------------------------


def test_the_crash_penalty_is_the_worst_step_for_every_step_left():
    assert abs(CRASH_STEP_COST - 1748.7801) < 1e-4
    # Without noise or control the helicopter falls: vD passes 5 m/s after 0.51 s.
    env = placed({}, noise_scale=0.0)
    for k in range(1, 7):
        _, reward, terminated, _, info = env.step(np.zeros(4))
        assert terminated == (k == 6)
    assert info == {"hovering_steps": 6, "crash": "velocity vD"}
    assert reward == pytest.approx(-1748.7801 * (6000 - 6), rel=1e-7)


@pytest.mark.parametrize("seed", range(6))
def test_the_zero_action_crashes_within_a_few_steps_with_noise(seed):
    env = gym.make(ENV_ID)
    env.reset(seed=seed)
    k, terminated = 0, False
    while not terminated and k < 20:
        _, reward, terminated, truncated, info = env.step(np.zeros(4))
        k += 1
    assert terminated and 4 <= k <= 9 and not truncated
    assert info["hovering_steps"] == k and info["crash"] in CRASH_CAUSES
    assert reward == pytest.approx(-CRASH_STEP_COST * (HORIZON - k))


@pytest.mark.parametrize(
    ("changes", "cause"),
    [
        ({POSITION: 19.99, VELOCITY: 2.0}, "position pN"),
        ({POSITION + 1: -19.99, VELOCITY + 1: -2.0}, "position pE"),
        ({VELOCITY: 5.2}, "velocity vN"),
        ({VELOCITY + 1: -5.2}, "velocity vE"),
        # The drag takes about 1.4 rad/s off in the first sub-step.
        ({RATE + 1: 14.5}, "rate q"),
        ({RATE + 2: -14.5}, "rate r"),
        # A 31° yaw: the attitude limit counts any rotation from level.
        ({QUATERNION + 2: math.sin(math.radians(15.5)),
          QUATERNION + 3: math.cos(math.radians(15.5))}, "attitude qw"),
        # Two limits crossed in the same sub-step: the first in the tested order is named.
        ({VELOCITY + 2: -5.5, RATE: 15.0}, "velocity vD"),
        ({POSITION + 1: 20.5, VELOCITY: 5.5}, "position pE"),
    ],
)
def test_a_crash_names_the_first_limit_crossed(changes, cause):
    env = placed({**changes, STEP: 100.0, helicopter.HOVERED: 100.0}, noise_scale=0.0)
    _, reward, terminated, _, info = env.step(hover_actions(np.zeros((1, 12)))[0])
    assert terminated and info == {"hovering_steps": 101, "crash": cause}
    assert reward == pytest.approx(-CRASH_STEP_COST * (HORIZON - 101))


def test_the_altitude_has_no_limit():
    env = placed({POSITION + 2: -500.0, VELOCITY + 2: 0.0}, noise_scale=0.0)
    _, reward, terminated, _, _ = env.step(hover_actions(np.zeros((1, 12)))[0])
    assert not terminated and reward < -(499.0**2)


def test_the_step_reaching_the_horizon_is_rewarded_zero():
    hover = hover_actions(np.zeros((1, 12)))[0]
    before_last = placed({STEP: 5998.0}).step(hover)
    last = placed({STEP: 5999.0}).step(hover)
    assert not before_last[2] and before_last[1] < 0.0  # the quadratic cost
    assert not last[2] and last[1] == 0.0
    # A crash on that step leaves no step to charge; one step earlier, one step.
    for k, expected in ((5999, 0.0), (5998, -CRASH_STEP_COST)):
        env = placed({STEP: float(k), VELOCITY: 6.0})
        _, reward, terminated, _, _ = env.step(hover)
        assert terminated and reward == expected
    # Past the original's horizon (a longer TimeLimit) the rewards stay 0.
    env = placed({STEP: 6500.0})
    assert env.step(hover)[1] == 0.0


def test_a_crash_sticks_and_the_quaternion_stays_unit_over_a_long_run():
    # Full rudder spins the helicopter at about 8.6 rad/s: it crashes on the attitude
    # limit, and the unwrapped env keeps integrating (60,000 sub-steps) after the crash,
    # placed back in the state each step reached (it refuses a step after a termination).
    env = placed({}, seed=3)
    worst, crashed_at = 0.0, None
    for k in range(1, HORIZON + 1):
        _, _, terminated, _, info = env.step(np.array([0.0, 0.0, 1.0, 0.23]))
        env.state = env.state
        if crashed_at is None and terminated:
            crashed_at = k
            assert info["crash"] == "attitude qw"
        assert terminated == (crashed_at is not None)
        worst = max(worst, abs(np.linalg.norm(env.state[QUATERNION : QUATERNION + 4]) - 1.0))
    assert crashed_at < 10 and info["hovering_steps"] == crashed_at
    assert worst < 1e-9


# -- the hover controller and the horizon ----------------------------------------------------


@pytest.mark.slow
def test_the_hover_controller_hovers_every_episode_to_the_horizon():
    returns = []
    for seed in (0, 1):
        vector = gym.make_vec(ENV_ID, num_envs=6, autoreset_mode=AutoresetMode.DISABLED)
        controller = HelicopterHoverPolicy(vector)
        observations, info = vector.reset(seed=seed)
        assert (info["hovering_steps"] == 0).all()
        total = np.zeros(6)
        norms = []
        for step in range(1, HORIZON + 1):
            observations, rewards, terminated, truncated, info = vector.step(
                controller.act(observations)
            )
            assert not terminated.any() and (truncated == (step == HORIZON)).all()
            total += rewards
            norms.append(np.linalg.norm(vector.states[:, QUATERNION : QUATERNION + 4], axis=1))
        # The last step (k = 6000) is rewarded 0; the one before is the quadratic cost.
        assert (rewards == 0.0).all() and "crash" not in info
        assert (info["hovering_steps"] == HORIZON).all() and info["_hovering_steps"].all()
        assert np.abs(np.array(norms) - 1.0).max() < 1e-9
        returns.extend(total)
    returns = np.array(returns)
    # The spec's measurement: about -960 to -995 (per-episode sd ≈ 57 over 100 episodes).
    assert ((returns > -1300) & (returns < -700)).all()
    assert -1050 < returns.mean() < -920
    assert len(set(returns.round(6))) == len(returns)  # the rows' noises differ


def test_the_hover_controller_is_the_spec_formula():
    observation = np.arange(1.0, 13.0)[None] / 10
    u, v, w, x, y, z, _, _, _, qx, qy, qz = observation[0]
    expected = [
        -0.0196 * y - 0.0367 * v - 0.7475 * qx + 0.02,
        -0.0185 * x - 0.0322 * u + 0.7904 * qy,
        -0.1969 * qz,
        0.0513 * z + 0.1348 * w + 0.23,
    ]
    np.testing.assert_allclose(hover_actions(observation)[0], expected, rtol=0, atol=1e-15)
    assert CONTROLLER_ENVS["hover"] == (ENV_ID,)
    with pytest.raises(ValueError, match=r"expected a Box of shape \(4,\)"):
        HelicopterHoverPolicy(gym.make("MountainCar-PB-v0"))


def test_the_random_policy_is_uniform_in_a_box():
    env = gym.make_vec(ENV_ID, num_envs=3)
    actions = RandomPolicy(env, seed=1).act(np.zeros((20000, 12)))
    assert actions.shape == (20000, 4) and actions.dtype == np.float64
    assert actions.min() >= -1.0 and actions.max() <= 1.0
    # U(-1, 1): mean 0, variance 1/3; 5 standard errors.
    assert np.abs(actions.mean(0)).max() < 5 * math.sqrt(1 / 3 / 20000)
    assert np.abs(actions.var(0) - 1 / 3).max() < 5 * math.sqrt(4 / 45 / 20000)
    np.testing.assert_array_equal(RandomPolicy(env, seed=1).act(np.zeros((5, 12))), actions[:5])
    unbounded = gym.make("MountainCarContinuous-v0")
    unbounded.action_space = gym.spaces.Box(-np.inf, np.inf, (1,))
    with pytest.raises(ValueError, match="expected a Box with finite bounds"):
        RandomPolicy(unbounded)


def test_rollout_runs_the_hover_controller(capsys):
    assert main(["rollout", ENV_ID, "--policy", "hover", "--episodes", "2"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"hovering_steps\s+mean 6000\.00\s+std 0\.00", out)
    returns = float(re.search(r"return\s+mean (-[\d.]+)", out).group(1))
    assert -1200 < returns < -800


# -- the vector env -------------------------------------------------------------------------


def test_registration_scoring_and_native_vector_env():
    assert ENV_ID in pb_envs.ENV_IDS and ENV_ID not in pb_envs.CLASSIC_ENV_IDS
    env = gym.make(ENV_ID)
    assert type(env.unwrapped) is HelicopterHoverEnv
    assert env.spec.max_episode_steps == HORIZON == 6000
    vector = gym.make_vec(ENV_ID, num_envs=3)
    assert type(vector) is HelicopterHoverVectorEnv and vector.max_episode_steps == HORIZON
    assert vector.single_action_space == env.action_space == gym.spaces.Box(-1, 1, (4,), np.float64)
    assert vector.single_observation_space == env.observation_space
    assert scoring_of(env) == scoring_of(vector) == HOVERING_STEPS


def test_check_env_passes_without_warnings():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(gym.make(ENV_ID).unwrapped)
        check_env(gym.make(ENV_ID, render_mode="rgb_array").unwrapped)
    assert [str(w.message) for w in caught] == []


def mixed_actions(observations: np.ndarray, episodes: np.ndarray) -> np.ndarray:
    """Hover in even episodes (truncated at the short horizon), fall in odd ones (crash)."""
    return np.where((episodes % 2 == 0)[:, None], hover_actions(observations), 0.0)


def test_one_row_reproduces_the_single_env_across_autoresets():
    horizon = 40
    single = gym.make(ENV_ID, max_episode_steps=horizon)
    vector = gym.make_vec(ENV_ID, num_envs=1, max_episode_steps=horizon)
    expected, expected_info = single.reset(seed=9)
    observations, info = vector.reset(seed=9)
    episode, ends = 0, {"terminated": 0, "truncated": 0}
    for _ in range(200):
        np.testing.assert_array_equal(observations[0], expected)
        assert info["hovering_steps"][0] == expected_info["hovering_steps"]
        actions = mixed_actions(observations, np.array([episode]))
        expected, reward, terminated, truncated, expected_info = single.step(actions[0])
        observations, rewards, terminateds, truncateds, info = vector.step(actions)
        np.testing.assert_array_equal(observations[0], expected)
        assert (rewards[0], terminateds[0], truncateds[0]) == (reward, terminated, truncated)
        assert info["hovering_steps"][0] == expected_info["hovering_steps"]
        if terminated:
            assert info["_crash"][0] and info["crash"][0] == expected_info["crash"]
        if terminated or truncated:
            ends["terminated" if terminated else "truncated"] += 1
            episode += 1
            expected, expected_info = single.reset()
            observations, rewards, _, _, info = vector.step(actions)  # NEXT_STEP restart
            assert rewards[0] == 0.0
    assert ends["terminated"] >= 2 and ends["truncated"] >= 2


def test_disabled_rows_skip_and_the_live_rows_draw_the_single_env_noise():
    n = 6
    vector = gym.make_vec(ENV_ID, num_envs=n, autoreset_mode="Disabled")
    observations, _ = vector.reset(seed=4)
    single = gym.make(ENV_ID).unwrapped
    single.reset(seed=0)
    falling = np.arange(n) % 3 == 1  # these rows crash within a few steps and freeze
    for _ in range(30):
        states = vector.states.copy()
        frozen = vector.prev_done.copy()
        actions = np.where(falling[:, None], 0.0, hover_actions(observations))
        single.np_random = copy.deepcopy(vector.np_random)
        observations, rewards, terminated, _, info = vector.step(actions)
        # The live rows, in row order, take the draws a single env would take in turn.
        for row in np.flatnonzero(~frozen):
            single.state = states[row].copy()
            observation, reward, done, _, single_info = single.step(actions[row])
            np.testing.assert_array_equal(observations[row], observation)
            assert (rewards[row], terminated[row]) == (reward, done)
            assert info["hovering_steps"][row] == single_info["hovering_steps"]
        assert vector.np_random.bit_generator.state == single.np_random.bit_generator.state
        np.testing.assert_array_equal(vector.states[frozen], states[frozen])
        assert (rewards[frozen] == 0.0).all() and not terminated[frozen].any()
        if terminated.any():
            assert (info["_crash"] == terminated).all()
            assert all(info["crash"][row] in CRASH_CAUSES for row in np.flatnonzero(terminated))
            assert all(info["crash"][row] is None for row in np.flatnonzero(~terminated))
    assert (vector.prev_done == falling).all()


def test_same_seed_same_trajectory_and_seeds_differ():
    def trajectory(seed, **kwargs):
        vector = gym.make_vec(ENV_ID, num_envs=3, **kwargs)
        observations, _ = vector.reset(seed=seed)
        recorded = []
        for _ in range(100):
            observations, rewards, *_ = vector.step(hover_actions(observations))
            recorded.append(np.column_stack([observations, rewards]))
        return np.array(recorded)

    np.testing.assert_array_equal(trajectory(42), trajectory(42))
    assert not np.array_equal(trajectory(42), trajectory(43))
    # Noise off: nothing is random, the seed does not matter, and every row is the same.
    quiet = trajectory(42, noise_scale=0.0)
    np.testing.assert_array_equal(quiet, trajectory(43, noise_scale=0.0))
    np.testing.assert_array_equal(quiet[:, 0], quiet[:, 2])


def test_noise_scale_scales_the_noise_and_zero_draws_nothing():
    env = placed({}, seed=1, noise_scale=0.0)
    generator_state = copy.deepcopy(env.np_random.bit_generator.state)
    env.step(TEST_ACTION)
    assert env.np_random.bit_generator.state == generator_state
    noises = {}
    for scale in (1.0, 2.0):
        env = placed({}, seed=1, noise_scale=scale)
        env.step(TEST_ACTION)
        noises[scale] = env.state[13:19].copy()
    np.testing.assert_allclose(noises[2.0], 2 * noises[1.0], rtol=1e-12)
    np.testing.assert_allclose(
        noises[1.0], 0.2 * 2 * helicopter.NOISE_STD * np.random.default_rng(1).standard_normal(6),
        rtol=1e-12,
    )


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf, "1", True, None])
def test_invalid_noise_scale_is_a_one_line_error(bad):
    pattern = r"^invalid noise_scale .*: expected a finite number >= 0$"
    with pytest.raises(ValueError, match=pattern):
        gym.make(ENV_ID, noise_scale=bad)
    with pytest.raises(ValueError, match=r"^invalid noise_scale"):
        gym.make_vec(ENV_ID, num_envs=2, noise_scale=bad)


def test_wind_pushes_the_helicopter_downwind():
    hover = hover_actions(np.zeros((1, 12)))[0]
    velocities = {}
    for wind in (None, (0.0, 0.0), (1.0, 0.0), (0.0, -0.5)):
        env = placed({}, noise_scale=0.0, wind=wind)
        env.step(hover)
        velocities[wind] = env.state[VELOCITY : VELOCITY + 3].copy()
    np.testing.assert_array_equal(velocities[None], velocities[(0.0, 0.0)])
    # The drag acts on the air speed u_b + W_b: a wind W = 5·(1, 0, 0) gives
    # -0.18·5 m/s² north for 0.1 s; W = 5·(0, -0.5, 0) gives +0.43·2.5 east.
    north = velocities[(1.0, 0.0)] - velocities[None]
    east = velocities[(0.0, -0.5)] - velocities[None]
    np.testing.assert_allclose(north, [-0.09, 0, 0], atol=2e-3)
    np.testing.assert_allclose(east, [0, 0.1075, 0], atol=3e-3)


@pytest.mark.parametrize("bad", [(1.5, 0.0), (0.0,), (0.0, 0.0, 0.0), (math.nan, 0.0), "ab", 1.0,
                                 (True, False), ((0.1,), (0.2, 0.3))])
def test_invalid_wind_is_a_one_line_error(bad):
    with pytest.raises(ValueError, match=r"^invalid wind .*: expected None or \(w0, w1\), two "):
        HelicopterHoverEnv(wind=bad)


def test_fixed_start_changes_nothing_the_start_is_deterministic():
    def run(**kwargs):
        env = gym.make(ENV_ID, **kwargs)
        starts = [env.reset(seed=3)[0]]
        for _ in range(3):
            for _ in range(5):
                env.step(np.zeros(4))
            starts.append(env.reset()[0])
        return np.array(starts)

    np.testing.assert_array_equal(run(fixed_start=True), run(fixed_start=False))
    assert (run() == 0.0).all()


# -- actions -------------------------------------------------------------------------------


def test_out_of_bound_actions_are_clipped_as_the_original():
    outside, clipped = np.array([2.0, -3.0, 0.5, 7.0]), np.array([1.0, -1.0, 0.5, 1.0])
    a, b = placed({}, seed=2), placed({}, seed=2)
    for _ in range(2):  # the second step crashes
        assert np.array_equal(a.step(outside)[0], b.step(clipped)[0])
    np.testing.assert_array_equal(a.state, b.state)
    np.testing.assert_array_equal(a.state[helicopter.ACTION :], clipped)
    # The rows draw different noise: compare with a vector env given the clipped actions.
    given, reference = gym.make_vec(ENV_ID, num_envs=2), gym.make_vec(ENV_ID, num_envs=2)
    given.reset(seed=2)
    reference.reset(seed=2)
    observations, *_ = given.step(np.array([outside, -outside]))
    np.testing.assert_array_equal(observations, reference.step(np.array([clipped, -clipped]))[0])


@pytest.mark.parametrize(
    "bad",
    [np.array([0.1, 0.2, 0.3]), np.array([0.1, np.nan, 0.0, 0.0]), np.array([np.inf, 0, 0, 0]),
     np.zeros((2, 4)), "0.1", None, [[0.1], [0.2, 0.3]], 0.5],
)
def test_bad_actions_are_one_line_errors_and_change_nothing(bad):
    env = placed({}, seed=1)
    env.step(TEST_ACTION)
    state = env.state.copy()
    generator_state = copy.deepcopy(env.np_random.bit_generator.state)
    with pytest.raises(ValueError, match=r"^invalid action .*: expected a finite real array of "
                                         r"shape \(4,\) \(the dynamics clip it into Box") as error:
        env.step(bad)
    assert "\n" not in str(error.value)
    np.testing.assert_array_equal(env.state, state)
    assert env.np_random.bit_generator.state == generator_state


def test_bad_vector_actions_are_one_line_errors_and_change_nothing():
    vector = gym.make_vec(ENV_ID, num_envs=50)
    vector.reset(seed=1)
    states = vector.states.copy()
    actions = np.zeros((50, 4))
    actions[17, 2] = np.nan
    for bad, pattern in ((actions, r"invalid action .* in row 17"),
                         (np.zeros((50, 3)), r"of shape \(50, 3\) and dtype float64")):
        with pytest.raises(ValueError, match=pattern) as error:
            vector.step(bad)
        assert "\n" not in str(error.value)
    np.testing.assert_array_equal(vector.states, states)
    assert (vector.steps == 0).all()


# -- rendering -----------------------------------------------------------------------------


def test_rgb_frames_follow_the_state():
    env = gym.make(ENV_ID, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    width, height = env.unwrapped.dynamics.screen_size
    assert frame.shape == (height, width, 3) and frame.dtype == np.uint8
    np.testing.assert_array_equal(env.render(), frame)
    env.step(np.array([0.3, -0.4, 0.2, 0.8]))
    moved = env.render()
    # The control bars, the step count and the attitude changed.
    assert (moved != frame).any(axis=2).sum() > 500
    unwrapped = env.unwrapped
    unwrapped.state[POSITION : POSITION + 3] = (10.0, -8.0, -12.0)
    assert (env.render() != moved).any(axis=2).sum() > 200
    env.close()
    vector = gym.make_vec(ENV_ID, num_envs=2, render_mode="rgb_array")
    vector.reset(seed=0)
    vector.step(np.array([TEST_ACTION, -TEST_ACTION]))
    frames = vector.render()
    assert len(frames) == 2 and frames[0].shape == (height, width, 3)
    assert (frames[0] != frames[1]).any()


def test_human_render_opens_a_window():
    import pygame

    env = gym.make(ENV_ID, render_mode="human")
    env.reset(seed=0)
    window = pygame.display.get_surface()
    assert window is not None and window.get_size() == env.unwrapped.dynamics.screen_size
    assert env.render() is None
    env.step(TEST_ACTION)
    env.close()
    assert not pygame.display.get_init()
