"""The order-n Fourier basis: feature counts, coefficient set, scaling, known values."""

import itertools
import math

import gymnasium as gym
import numpy as np
import pytest

import pb_envs  # noqa: F401  (registers the env ids)
from agents.fourier import FourierBasis


@pytest.mark.parametrize(
    ("env_id", "count"),
    [("CorridorWorld-PB-v0", 4), ("MountainCar-PB-v0", 16), ("Acrobot-PB-v0", 256)],
)
def test_order_three_feature_counts_on_the_paper_domains(env_id, count):
    space = gym.make(env_id).observation_space
    basis = FourierBasis(space.low, space.high, order=3)
    assert basis.n_features == count == 4 ** space.shape[0]
    assert basis.features(space.sample()).shape == (count,)


def test_coefficients_are_every_integer_vector_once_zero_first():
    basis = FourierBasis([0.0, 0.0], [1.0, 1.0], order=2)
    as_tuples = [tuple(int(v) for v in c) for c in basis.coefficients]
    assert as_tuples == list(itertools.product(range(3), repeat=2))
    assert as_tuples[0] == (0, 0)
    assert len(set(as_tuples)) == 9


def test_scaling_maps_the_bounds_to_the_unit_cube_and_clips():
    basis = FourierBasis([-1.2, -0.07], [0.6, 0.07], order=3)
    scaled = basis.scale(np.array([[-1.2, -0.07], [0.6, 0.07], [-0.3, 0.0], [5.0, -1.0]]))
    assert np.allclose(scaled, [[0, 0], [1, 1], [0.5, 0.5], [1, 0]], rtol=0, atol=1e-15)


def test_feature_values_at_known_points():
    basis = FourierBasis([-1.2, -0.07], [0.6, 0.07], order=3)
    # At the low corner every feature is cos(0) = 1.
    assert np.allclose(basis.features(np.array([-1.2, -0.07])), 1.0, rtol=0, atol=1e-15)
    # At the middle (0.5, 0.5): cos(π (c1 + c2) / 2), by hand for every c.
    middle = basis.features(np.array([-0.3, 0.0]))
    expected = [math.cos(math.pi * (a + b) / 2) for a, b in itertools.product(range(4), repeat=2)]
    assert np.allclose(middle, expected, rtol=0, atol=1e-12)
    # A general point, one feature by hand: c = (2, 1) is index 2·4 + 1.
    state = np.array([0.15, 0.021])
    s1, s2 = (0.15 + 1.2) / 1.8, (0.021 + 0.07) / 0.14
    assert basis.features(state)[9] == pytest.approx(math.cos(math.pi * (2 * s1 + s2)), abs=1e-12)
    # A batch equals the states one at a time.
    batch = np.array([[-1.0, 0.01], [0.4, -0.05]])
    assert np.allclose(basis.features(batch), [basis.features(s) for s in batch], atol=1e-15)


def test_learning_rate_scales_are_inverse_coefficient_norms():
    basis = FourierBasis([0.0, 0.0], [1.0, 1.0], order=3)
    scales = basis.learning_rate_scales()
    assert scales[0] == 1.0
    for c, scale in zip(basis.coefficients[1:], scales[1:], strict=True):
        assert scale == pytest.approx(1.0 / math.sqrt(c @ c), rel=1e-15)


@pytest.mark.parametrize(
    ("low", "high", "order", "message"),
    [
        ([0.0], [1.0], -1, "invalid order -1"),
        ([0.0], [np.inf], 3, "finite bounds"),
        ([1.0], [1.0], 3, "high > low"),
        ([0.0, 0.0], [1.0], 3, "shape"),
    ],
)
def test_bad_bounds_and_orders_are_clear_errors(low, high, order, message):
    with pytest.raises(ValueError, match=message):
        FourierBasis(low, high, order=order)
