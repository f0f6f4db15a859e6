"""The action checks (pb_envs.actions), and a continuous-action dynamics run by the classic envs."""

from __future__ import annotations

import copy
import warnings

import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.utils.env_checker import check_env

from pb_envs.actions import check_action, validated_actions
from pb_envs.classic import BatchedDynamics, ClassicEnv, ClassicVectorEnv

DT = 0.1
FORCE_NOISE = 0.3
MAX_SPEED = 2.0
HORIZON = 60
BOX = spaces.Box(-1.0, 1.0, (1,), np.float64)


class PointMassDynamics(BatchedDynamics):
    """A point mass on [-1, 1], pushed by a force in [-1, 1] with Gaussian noise on the push:
    v' = clip(v + DT·(a + FORCE_NOISE·ε), -MAX_SPEED, MAX_SPEED), x' = x + DT·v'; it ends
    on leaving [-1, 1] (overshooting by at most DT·MAX_SPEED)."""

    observation_space = spaces.Box(
        np.array([-1.0 - DT * MAX_SPEED, -MAX_SPEED]),
        np.array([1.0 + DT * MAX_SPEED, MAX_SPEED]),
        dtype=np.float64,
    )
    action_space = BOX

    def sample_starts(self, rng, n):
        return np.column_stack([rng.uniform(-0.5, 0.5, size=n), np.zeros(n)])

    def forces(self, actions):
        return actions[:, 0]

    def transition(self, states, actions, rng, skipped=None):
        live = np.ones(len(states), dtype=bool) if skipped is None else ~skipped
        noise = rng.standard_normal(int(live.sum()))
        velocity = states[live, 1] + DT * (self.forces(actions[live]) + FORCE_NOISE * noise)
        velocity = np.clip(velocity, -MAX_SPEED, MAX_SPEED)
        position = states[live, 0] + DT * velocity
        next_states = states.copy()
        next_states[live] = np.column_stack([position, velocity])
        terminated = np.zeros(len(states), dtype=bool)
        terminated[live] = np.abs(position) >= 1.0
        rewards = np.zeros(len(states))
        rewards[live] = np.where(terminated[live], 0.0, -1.0)
        return next_states, rewards, terminated


class ClippingPointMassDynamics(PointMassDynamics):
    """The point mass whose simulator clips the force into [-1, 1] itself."""

    clips_actions = True

    def forces(self, actions):
        return np.clip(actions[:, 0], -1.0, 1.0)


def point_mass_env(dynamics=None):
    env = ClassicEnv(dynamics or PointMassDynamics())
    env.reset(seed=3)
    return env


def point_mass_vector(num_envs, dynamics=None):
    vector = ClassicVectorEnv(dynamics or PointMassDynamics(), num_envs, HORIZON)
    vector.reset(seed=3)
    return vector


def expected_step(state, force, rng):
    """The point mass's step written out for one row, drawing from ``rng``."""
    velocity = state[1] + DT * (force + FORCE_NOISE * rng.standard_normal())
    velocity = min(max(velocity, -MAX_SPEED), MAX_SPEED)
    return np.array([state[0] + DT * velocity, velocity])


# -- the Discrete branch ---------------------------------------------------------------


def test_discrete_batch_is_cast_to_int64_and_respects_the_start():
    space = spaces.Discrete(3, start=1)
    actions = validated_actions(np.array([1, 3, 2], dtype=np.int32), space, 3)
    assert actions.dtype == np.int64 and actions.tolist() == [1, 3, 2]
    for bad, row in ((np.array([1, 0, 2]), 1), (np.array([1, 2, 4]), 2)):
        with pytest.raises(ValueError, match=rf"invalid action {bad[row]} in row {row}: "):
            validated_actions(bad, space, 3)


def test_discrete_batch_of_floats_is_an_error_not_a_truncation():
    with pytest.raises(ValueError, match=r"shape \(3,\) and dtype float64: expected an integer"):
        validated_actions(np.array([0.0, 1.9, 1.0]), spaces.Discrete(3), 3)


def test_single_discrete_action_is_returned_as_given_or_refused():
    space = spaces.Discrete(3)
    assert check_action(2, space) == 2
    assert check_action(np.int64(1), space) == 1
    for bad in (3, -1, 1.0, "1", None):
        with pytest.raises(ValueError, match=r"invalid action .*: expected an element of Discrete"):
            check_action(bad, space)


# -- the Box branch, one action ----------------------------------------------------------


def test_single_box_action_is_cast_to_the_space_dtype_without_truncation():
    action = check_action([0.7], BOX)
    assert action.dtype == np.float64 and action.tolist() == [0.7]
    assert check_action(np.array([1], dtype=np.int32), BOX).tolist() == [1.0]
    narrow = spaces.Box(-1.0, 1.0, (2,), np.float32)
    cast = check_action(np.array([0.25, -0.5]), narrow)
    assert cast.dtype == np.float32 and cast.tolist() == [0.25, -0.5]


@pytest.mark.parametrize(
    ("bad", "named"),
    [
        (np.array([np.nan]), r"array\(\[nan\]\)"),
        (np.array([np.inf]), r"array\(\[inf\]\)"),
        (np.array([-np.inf]), r"array\(\[-inf\]\)"),
        (np.array([1.5]), r"array\(\[1\.5\]\)"),
        (np.array([-1.01]), r"array\(\[-1\.01\]\)"),
        (np.array([True]), r"of shape \(1,\) and dtype bool"),
        (np.array(["0.5"]), r"of shape \(1,\) and dtype <U3"),
        (np.array([0.5], dtype=object), r"of shape \(1,\) and dtype object"),
        (np.array([0.5 + 0j]), r"of shape \(1,\) and dtype complex128"),
        (np.array([0.5, 0.5]), r"of shape \(2,\) and dtype float64"),
        (np.zeros((50, 1)), r"of shape \(50, 1\) and dtype float64"),
        (np.array(0.5), r"of shape \(\) and dtype float64"),
        (0.5, r"of shape \(\) and dtype float64"),
        (None, r"of shape \(\) and dtype object"),
        ([[0.5], [0.5, 0.1]], r"of type list"),
    ],
)
def test_single_box_action_errors(bad, named):
    pattern = rf"^invalid action {named}: expected a finite element of Box\(-1\.0, 1\.0, \(1,\)"
    with pytest.raises(ValueError, match=pattern) as error:
        check_action(bad, BOX)
    assert "\n" not in str(error.value)


def test_single_box_action_out_of_bounds_is_accepted_as_given_when_the_dynamics_clip():
    assert check_action(np.array([5.0]), BOX, clips_actions=True).tolist() == [5.0]
    for bad in (np.array([np.nan]), np.array([np.inf]), np.array([0.5, 0.5])):
        with pytest.raises(ValueError, match=r"expected a finite real array of shape \(1,\)"):
            check_action(bad, BOX, clips_actions=True)


def test_a_float_too_large_for_a_float32_box_is_not_finite():
    wide = spaces.Box(-np.inf, np.inf, (1,), np.float32)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match=r"invalid action array\(\[1.e\+300\]\)"):
            check_action(np.array([1e300]), wide)


def test_a_long_box_action_is_named_on_one_line():
    space = spaces.Box(-1.0, 1.0, (40,), np.float64)
    bad = np.full(40, 2.0)
    with pytest.raises(ValueError) as error:
        check_action(bad, space)
    assert "\n" not in str(error.value) and "2." in str(error.value)


# -- the Box branch, a batch -------------------------------------------------------------


def test_box_batch_is_cast_to_the_space_dtype():
    actions = validated_actions([[0.5], [-1.0], [1.0]], BOX, 3)
    assert actions.dtype == np.float64 and actions.tolist() == [[0.5], [-1.0], [1.0]]
    from_float32 = validated_actions(np.array([[0.1]], dtype=np.float32), BOX, 1)
    assert from_float32.dtype == np.float64
    assert from_float32[0, 0] == np.float64(np.float32(0.1))
    assert validated_actions(np.array([[1], [0]]), BOX, 2).tolist() == [[1.0], [0.0]]


@pytest.mark.parametrize(
    ("bad", "pattern"),
    [
        (np.zeros(5), r"shape \(5,\) and dtype float64: expected a real array of shape \(5, 1\)"),
        (np.zeros((4, 1)), r"shape \(4, 1\)"),
        (np.zeros((5, 2)), r"shape \(5, 2\)"),
        (np.zeros((5, 1), dtype=bool), r"dtype bool"),
        (np.zeros((5, 1), dtype=object), r"dtype object"),
        (np.full((5, 1), "0"), r"dtype <U1"),
        (np.zeros((5, 1), dtype=complex), r"dtype complex128"),
    ],
)
def test_malformed_box_batches_are_named_by_shape_and_dtype(bad, pattern):
    with pytest.raises(ValueError, match=pattern):
        validated_actions(bad, BOX, 5)


@pytest.mark.parametrize(
    ("value", "clips_actions"),
    [
        (np.nan, False),
        (np.inf, False),
        (-np.inf, False),
        (1.5, False),
        (np.nan, True),
        (np.inf, True),
    ],
)
def test_a_bad_box_row_is_named_on_one_short_line(value, clips_actions):
    n = 10_000
    actions = np.zeros((n, 1))
    actions[7213] = value
    with pytest.raises(ValueError, match=r"in row 7213: expected a finite") as error:
        validated_actions(actions, BOX, n, clips_actions=clips_actions)
    message = str(error.value)
    assert "\n" not in message and len(message) < 160
    assert f"invalid action array([{value}])" in message


def test_box_batch_out_of_bounds_is_accepted_as_given_when_the_dynamics_clip():
    actions = np.array([[3.0], [-7.5], [0.25]])
    np.testing.assert_array_equal(validated_actions(actions, BOX, 3, clips_actions=True), actions)


def test_spaces_without_a_check_are_a_type_error():
    with pytest.raises(TypeError, match=r"no batch action check for the space MultiBinary"):
        validated_actions(np.zeros((2, 3), dtype=np.int8), spaces.MultiBinary(3), 2)
    integer_box = spaces.Box(0, 5, (1,), np.int64)
    with pytest.raises(TypeError, match=r"expected a floating Box"):
        validated_actions(np.zeros((2, 1), dtype=np.int64), integer_box, 2)
    with pytest.raises(TypeError, match=r"expected a floating Box"):
        check_action(np.zeros(1, dtype=np.int64), integer_box)


# -- a continuous-action dynamics through ClassicEnv and ClassicVectorEnv ----------------


def test_check_env_passes_for_a_box_action_env():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        # The point mass draws nothing: the render check has nothing to test.
        check_env(ClassicEnv(PointMassDynamics()), skip_render_check=True)
    assert [str(w.message) for w in caught] == []


def test_single_env_float_action_reaches_the_dynamics_untruncated():
    env = point_mass_env()
    replica = copy.deepcopy(env.np_random)
    state = env.state.copy()
    observation, reward, terminated, truncated, _ = env.step(np.array([0.7]))
    np.testing.assert_array_equal(observation, expected_step(state, 0.7, replica))
    assert (reward, terminated, truncated) == (-1.0, False, False)
    # A float32 action is cast to the space's float64, not rounded to an integer.
    state = env.state.copy()
    observation, *_ = env.step(np.array([0.3], dtype=np.float32))
    expected = expected_step(state, float(np.float32(0.3)), replica)
    np.testing.assert_array_equal(observation, expected)


def test_vector_env_float_actions_reach_the_dynamics_untruncated():
    vector = point_mass_vector(4)
    replica = copy.deepcopy(vector.np_random)
    states = vector.states.copy()
    forces = np.array([[0.7], [-0.45], [0.999], [-1.0]])
    observations, rewards, *_ = vector.step(forces)
    for row in range(4):
        expected = expected_step(states[row], forces[row, 0], replica)
        np.testing.assert_array_equal(observations[row], expected)
    assert (rewards == -1.0).all()


def test_out_of_bound_actions_are_errors_that_change_nothing():
    env, vector = point_mass_env(), point_mass_vector(3)
    cases = (
        (env, np.array([4.0]), r"^invalid action array\(\[4\.\]\): expected a finite element"),
        (vector, np.array([[0.2], [4.0], [-0.2]]), r"^invalid action array\(\[4\.\]\) in row 1: "),
    )
    for target, action, pattern in cases:
        state = (env.state if target is env else vector.states).copy()
        generator_state = target.np_random.bit_generator.state
        with pytest.raises(ValueError, match=pattern):
            target.step(action)
        assert target.np_random.bit_generator.state == generator_state
        np.testing.assert_array_equal(env.state if target is env else vector.states, state)
    assert (vector.steps == 0).all()


def test_out_of_bound_actions_reach_a_clipping_dynamics_as_given():
    env = point_mass_env(ClippingPointMassDynamics())
    replica = copy.deepcopy(env.np_random)
    state = env.state.copy()
    observation, *_ = env.step(np.array([4.0]))
    np.testing.assert_array_equal(observation, expected_step(state, 1.0, replica))
    vector = point_mass_vector(3, ClippingPointMassDynamics())
    replica = copy.deepcopy(vector.np_random)
    states = vector.states.copy()
    observations, *_ = vector.step(np.array([[0.2], [4.0], [-9.0]]))
    for row, force in enumerate((0.2, 1.0, -1.0)):
        np.testing.assert_array_equal(observations[row], expected_step(states[row], force, replica))


def test_non_finite_actions_are_errors_even_when_the_dynamics_clip():
    env = point_mass_env(ClippingPointMassDynamics())
    vector = point_mass_vector(3, ClippingPointMassDynamics())
    with pytest.raises(ValueError, match=r"invalid action array\(\[nan\]\)"):
        env.step(np.array([np.nan]))
    with pytest.raises(ValueError, match=r"invalid action array\(\[inf\]\) in row 2"):
        vector.step(np.array([[0.0], [0.0], [np.inf]]))
    assert (vector.steps == 0).all()


def test_one_row_vector_reproduces_the_single_box_env():
    single = ClassicEnv(PointMassDynamics())
    vector = ClassicVectorEnv(PointMassDynamics(), 1, HORIZON)
    expected, _ = single.reset(seed=11)
    observations, _ = vector.reset(seed=11)
    np.testing.assert_array_equal(observations[0], expected)
    rng = np.random.default_rng(2)
    episodes = steps = 0
    while episodes < 3:
        force = rng.uniform(-1.0, 1.0, size=(1, 1))
        expected, reward, terminated, truncated, _ = single.step(force[0])
        steps += 1
        truncated = truncated or steps == HORIZON
        observations, rewards, terminateds, truncateds, _ = vector.step(force)
        np.testing.assert_array_equal(observations[0], expected)
        assert (rewards[0], terminateds[0], truncateds[0]) == (reward, terminated, truncated)
        if terminated or truncated:
            episodes += 1
            steps = 0
            expected, _ = single.reset()
            observations, rewards, *_ = vector.step(rng.uniform(-1.0, 1.0, size=(1, 1)))
            np.testing.assert_array_equal(observations[0], expected)
            assert rewards[0] == 0.0
