"""Sarsa(λ): Dabney–Barto alpha bounds, ε-greedy ties, learning, persistence."""

import numpy as np
import pytest

import pb_envs  # noqa: F401  (registers the env ids)
from agents.fourier import FourierBasis
from agents.policies import EpsilonGreedyFamily
from agents.sarsa import SarsaLambda, sarsa_lambda_update


def _td_error(weights, features, action, reward, next_features, next_action, discount):
    if next_features is None:
        return reward - weights[action] @ features
    return reward + discount * weights[next_action] @ next_features - weights[action] @ features


def test_alpha_bounds_never_increase_alpha_nor_flip_the_td_error():
    rng = np.random.default_rng(0)
    basis = FourierBasis([-1.2, -0.07], [0.6, 0.07], order=3)
    scales = basis.learning_rate_scales()
    weights = rng.normal(size=(3, basis.n_features))
    traces = np.zeros_like(weights)
    alpha, bounded = 1.0, 0
    for _ in range(500):
        state = rng.uniform(basis.low, basis.high)
        action, next_action = rng.integers(0, 3, size=2)
        terminal = rng.random() < 0.2
        features = basis.features(state)
        next_features = None if terminal else basis.features(rng.uniform(basis.low, basis.high))
        reward = float(rng.choice([-1.0, 1.0]))
        traces *= 0.9
        traces[action] += features
        before = _td_error(weights, features, action, reward, next_features, next_action, 1.0)
        new_step, delta = sarsa_lambda_update(
            weights, traces, scales, features, action, reward, next_features, next_action,
            1.0, alpha,
        )
        after = _td_error(weights, features, action, reward, next_features, next_action, 1.0)
        assert delta == pytest.approx(before, abs=1e-12)
        assert new_step <= alpha
        bounded += new_step < alpha
        # The update moves δ to δ(1 + αx); the bound keeps 1 + αx >= 0: no sign change.
        scaled = traces * scales
        x = -(scaled[action] @ features)
        if next_features is not None:
            x += scaled[next_action] @ next_features
        assert after == pytest.approx(before * (1.0 + new_step * x), abs=1e-9)
        assert before * after >= -1e-9 * max(1.0, before**2)
        alpha = new_step
        if terminal:
            traces[:] = 0.0
    assert bounded > 0  # the bound did bind: the test exercised it
    assert alpha < 0.1


def test_alpha_is_left_alone_when_x_is_not_negative():
    weights = np.zeros((2, 1))
    traces = np.array([[1.0], [0.0]])
    # x = γ e_{a'}·φ' - e_a·φ = 1·2 - 1·1 = 1 > 0: no bound.
    step, delta = sarsa_lambda_update(
        weights, traces, np.ones(1), np.array([1.0]), 0, -1.0, np.array([2.0]), 0, 1.0, 0.5
    )
    assert step == 0.5 and delta == -1.0
    assert weights[0, 0] == pytest.approx(-0.5)


def test_epsilon_greedy_splits_ties_and_sums_to_one():
    values = np.array([[0.0, 0.0, -1.0], [2.0, 1.0, 0.0]])
    probabilities = EpsilonGreedyFamily(0.3).distribution(values)
    assert np.allclose(probabilities, [[0.45, 0.45, 0.1], [0.8, 0.1, 0.1]], atol=1e-15)


@pytest.mark.slow
def test_sarsa_learns_corridor_and_mountain_car(tmp_path):
    """Paper protocol (a fresh start every episode), the paper's hyperparameters.

    Corridor: 20 iterations of m = 5 episodes; random walks take about 170 of the 200
    steps, the optimum 23: the last 5 iterations must average under 50. Mountain Car:
    10 iterations of m = 5; a random policy never reaches the goal in 2000 steps, the
    optimum takes 86: the last 3 iterations must average under 300.
    """
    corridor = SarsaLambda(n_trajectories=5)
    history = corridor.learn("CorridorWorld-PB-v0", 20, seed=1)
    assert np.mean([r.mean_steps for r in history[-5:]]) < 50
    car = SarsaLambda(n_trajectories=5)
    history = car.learn("MountainCar-PB-v0", 10, seed=2)
    assert history[0].env_steps == round(history[0].mean_steps * 5)
    assert np.mean([r.mean_steps for r in history[-3:]]) < 300
    assert all(r.iteration == k + 1 for k, r in enumerate(history))
    # The saved learner gives the same policy.
    car.save(tmp_path / "sarsa.json")
    loaded = SarsaLambda.load(tmp_path / "sarsa.json")
    states = np.random.default_rng(0).uniform([-1.2, -0.07], [0.6, 0.07], size=(100, 2))
    assert np.array_equal(
        loaded.behaviour_probabilities(states), car.behaviour_probabilities(states)
    )
    assert np.array_equal(
        loaded.act(states, deterministic=True, rng=np.random.default_rng(0)),
        car.act(states, deterministic=True, rng=np.random.default_rng(0)),
    )
    assert loaded.alpha == car.alpha < 1.0


def test_same_seed_same_run():
    first = SarsaLambda(n_trajectories=3).learn("CorridorWorld-PB-v0", 2, seed=7)
    second = SarsaLambda(n_trajectories=3).learn("CorridorWorld-PB-v0", 2, seed=7)
    assert [r.mean_steps for r in first] == [r.mean_steps for r in second]
    assert [r.mean_return for r in first] == [r.mean_return for r in second]
