"""The policy families: distributions, draws, and their derivatives against finite differences."""

import numpy as np
import pytest

from agents.policies import (
    EpsilonGreedyFamily,
    GaussianFamily,
    GibbsFamily,
    draw_categorical,
    softmax,
)


def _finite_difference(function, preferences, actions, step=1e-6):
    """d function(preferences)[i] / d preferences[i, actions[i]], row by row."""
    rows = np.arange(len(actions))
    up, down = preferences.copy(), preferences.copy()
    up[rows, actions] += step
    down[rows, actions] -= step
    return (function(up) - function(down)) / (2 * step)


@pytest.mark.parametrize("epsilon", [0.0, 0.3])
def test_gibbs_derivatives_match_finite_differences(epsilon):
    rng = np.random.default_rng(0)
    preferences = rng.normal(size=(6, 4))
    actions = rng.integers(0, 4, size=6)
    family = GibbsFamily(epsilon)
    # Eq. 3: ∂π/∂Ψ at the taken action.
    numeric = _finite_difference(
        lambda p: family.policy_probabilities(p, actions), preferences, actions
    )
    assert np.allclose(family.gradient(preferences, actions), numeric, atol=1e-8)
    numeric_log = _finite_difference(
        lambda p: np.log(family.probabilities(p, actions)), preferences, actions
    )
    assert np.allclose(family.log_gradient(preferences, actions), numeric_log, atol=1e-8)


def test_gibbs_behaviour_mixes_epsilon_uniformly():
    preferences = np.array([[0.0, np.log(3.0)]])
    beta = GibbsFamily(0.2).distribution(preferences)
    assert np.allclose(beta, [[0.8 * 0.25 + 0.1, 0.8 * 0.75 + 0.1]], atol=1e-15)
    actions, tied = GibbsFamily(0.2).greedy(preferences, np.array([0.99]))
    assert actions.tolist() == [1] and tied.tolist() == [False]


def test_draws_follow_the_distribution_and_store_the_drawn_probability():
    family = GibbsFamily(0.0)
    preferences = np.repeat(np.log([[0.2, 0.5, 0.3]]), 20000, axis=0)
    actions, stored = family.sample(preferences, np.random.default_rng(1))
    frequencies = np.bincount(actions, minlength=3) / len(actions)
    # 20,000 draws: a standard error of at most 0.0036 per frequency.
    assert np.allclose(frequencies, [0.2, 0.5, 0.3], atol=0.015)
    assert np.allclose(stored, np.array([0.2, 0.5, 0.3])[actions])


def test_the_categorical_draw_uses_one_uniform_per_row():
    rng, copy = np.random.default_rng(5), np.random.default_rng(5)
    drawn = draw_categorical(np.array([[0.5, 0.5], [0.1, 0.9], [1.0, 0.0]]), rng)
    u = copy.random(3)
    assert drawn.tolist() == [int(u[0] >= 0.5), int(u[1] >= 0.1), 0]
    assert rng.random() == copy.random()


def test_epsilon_greedy_splits_the_greedy_mass_among_ties():
    beta = EpsilonGreedyFamily(0.1).distribution(np.array([[1.0, 1.0, 0.0], [0.0, 2.0, 1.0]]))
    assert np.allclose(beta, [[0.45 + 0.1 / 3, 0.45 + 0.1 / 3, 0.1 / 3],
                              [0.1 / 3, 0.9 + 0.1 / 3, 0.1 / 3]])
    tie = np.array([[1.0, 1.0, 0.0]])
    assert EpsilonGreedyFamily(0.1).greedy(tie, np.array([0.49]))[0].tolist() == [0]
    assert EpsilonGreedyFamily(0.1).greedy(tie, np.array([0.5]))[0].tolist() == [1]


@pytest.mark.parametrize("family", [GibbsFamily(0.0), GibbsFamily(0.1, "greedy"),
                                    EpsilonGreedyFamily(0.1)])
def test_the_greedy_action_breaks_ties_uniformly_by_the_rows_uniforms(family):
    # protocol.md: the mode; among c maximisers (to the last bit) the k-th, k = floor(u·c).
    preferences = np.array([[2.0, 0.5, 2.0, 2.0], [0.0, 1.0, np.nextafter(1.0, 0.0), 0.0]])
    uniforms = np.array([0.5, 0.99])
    actions, tied = family.greedy(preferences, uniforms)
    assert actions.tolist() == [2, 1] and tied.tolist() == [True, False]
    constant = np.zeros((30000, 4))
    actions, tied = family.greedy(constant, np.random.default_rng(3).random(30000))
    assert tied.all()
    # 30,000 rows: each frequency's standard error is 0.0025.
    assert np.allclose(np.bincount(actions, minlength=4) / 30000, 0.25, atol=0.01)
    with pytest.raises(ValueError, match=r"invalid tie_uniforms of shape \(3,\): expected"):
        family.greedy(preferences, np.zeros(3))


def test_gaussian_density_and_eq4_gradient():
    family = GaussianFamily(0.05, low=-np.ones(2), high=np.ones(2))
    mean = np.array([[0.1, -0.2]])
    action = np.array([[0.13, -0.25]])
    expected = np.prod(
        np.exp(-0.5 * ((action - mean) / 0.05) ** 2) / (0.05 * np.sqrt(2 * np.pi))
    )
    assert family.probabilities(mean, action)[0] == pytest.approx(expected, rel=1e-12)
    for k in range(2):
        step = np.zeros_like(mean)
        step[0, k] = 1e-7
        numeric = (family.policy_probabilities(mean + step, action)
                   - family.policy_probabilities(mean - step, action)) / 2e-7
        assert family.gradient(mean, action)[0, k] == pytest.approx(numeric[0], rel=1e-5)
    assert family.log_gradient(mean, action) == pytest.approx((action - mean) / 0.05**2)


def test_gaussian_samples_are_clipped_to_the_box_and_greedy_is_the_mean():
    family = GaussianFamily(0.05, low=-np.ones(1), high=np.ones(1))
    preferences = np.full((5000, 1), 0.98)
    actions, density = family.sample(preferences, np.random.default_rng(0))
    assert actions.max() == 1.0 and (actions <= 1.0).all()
    assert 0.9 < actions.mean() < 0.99
    assert np.allclose(density, family.probabilities(preferences, actions))
    actions, tied = family.greedy(np.array([[1.7], [0.3]]), np.zeros(2))
    assert actions.tolist() == [[1.0], [0.3]] and not tied.any()


def test_softmax_is_shift_invariant_and_stable():
    assert np.allclose(softmax(np.array([[1000.0, 1001.0]])), softmax(np.array([[0.0, 1.0]])))


def test_greedy_sampling_takes_the_argmax_and_stores_the_gibbs_probability():
    family = GibbsFamily(0.0, sampling="greedy")
    preferences = np.array([[0.0, 2.0, 1.0], [3.0, -1.0, 0.0]])
    actions, stored = family.sample(preferences, np.random.default_rng(0))
    assert actions.tolist() == [1, 0]
    # p_t is π(a_t|s_t), the Gibbs probability of the action taken, not 1.
    assert np.allclose(stored, softmax(preferences)[[0, 1], [1, 0]])
    assert np.array_equal(family.distribution(preferences), [[0, 1, 0], [1, 0, 0]])


def test_greedy_sampling_breaks_ties_uniformly_and_is_uniform_on_a_constant_potential():
    family = GibbsFamily(0.0, sampling="greedy")
    tied = np.repeat([[1.0, 5.0, 5.0, 0.0]], 20000, axis=0)
    actions, stored = family.sample(tied, np.random.default_rng(1))
    counts = np.bincount(actions, minlength=4) / len(actions)
    # 20,000 draws of a fair coin between actions 1 and 2: sd 0.0035.
    assert counts[0] == 0 and counts[3] == 0 and abs(counts[1] - 0.5) < 0.015
    constant = np.ones((20000, 3))  # Ψ0 before the first tree
    actions, stored = family.sample(constant, np.random.default_rng(2))
    assert np.allclose(np.bincount(actions) / len(actions), 1 / 3, atol=0.015)
    assert np.allclose(stored, 1 / 3)


def test_greedy_sampling_explores_with_probability_epsilon():
    family = GibbsFamily(0.3, sampling="greedy")
    preferences = np.repeat([[0.0, 4.0]], 20000, axis=0)
    actions, _ = family.sample(preferences, np.random.default_rng(3))
    # Action 0 only when exploring and the random action is 0: 0.3 · 0.5.
    assert abs(np.mean(actions == 0) - 0.15) < 0.01
    assert np.allclose(family.distribution(preferences[:1]), [[0.15, 0.85]])
    # The labels see the Gibbs policy with ε whichever sampler drew the actions.
    gibbs = GibbsFamily(0.3)
    assert np.array_equal(family.log_gradient(preferences[:2], np.array([0, 1])),
                          gibbs.log_gradient(preferences[:2], np.array([0, 1])))


def test_an_unknown_sampling_is_a_clear_error():
    with pytest.raises(ValueError, match=r"^invalid sampling 'thompson': expected one of "
                                         r"'gibbs', 'greedy'$"):
        GibbsFamily(0.0, sampling="thompson")
