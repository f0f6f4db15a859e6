"""The continuous-action learners: the Gaussian family with exploration, PolicyBoost's and
NPPG's labels per action dimension, the authors' first-iteration sampler, linear
Gaussian REINFORCE, persistence, and learning on the helicopter."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import agents
import pb_envs
from agents.nppg import nppg_examples
from agents.policies import GaussianFamily
from agents.policyboost import PolicyBoost, _Sample, centralised_labels, ranking_labels
from agents.reinforce import Reinforce, linear_features, linear_gaussian_update
from agents.trees.potential import VectorTreePotential
from pb_core.scoring import HOVERING_STEPS
from pb_core.trajectory import Trajectory

HELICOPTER = pb_envs.HELICOPTER_ID
BOX = spaces.Box(-1.0, 1.0, (2,), np.float64)


def _family(epsilon=0.0, width=0.1):
    return GaussianFamily(width, BOX.low, BOX.high, epsilon)


def test_gaussian_exploration_mixes_the_uniform_density_of_the_box():
    family = _family(epsilon=0.25)
    preferences = np.array([[0.1, -0.2], [0.5, 0.5]])
    actions = np.array([[0.15, -0.1], [-0.9, 0.3]])
    z = (actions - preferences) / 0.1
    density = np.exp(-0.5 * (z**2).sum(axis=1)) / (2 * np.pi * 0.1**2)
    expected = 0.75 * density + 0.25 / 4.0  # the box [-1, 1]^2 has volume 4
    assert np.allclose(family.probabilities(preferences, actions), expected, rtol=1e-12)
    assert np.allclose(family.policy_probabilities(preferences, actions), density, rtol=1e-12)
    assert np.allclose(family.log_behaviour(preferences, actions), np.log(expected), rtol=1e-12)


@pytest.mark.parametrize("epsilon", [0.0, 0.3])
def test_gaussian_log_gradient_is_the_derivative_of_log_behaviour(epsilon):
    family = _family(epsilon)
    preferences = np.array([[0.1, -0.2], [0.3, 0.0]])
    actions = np.array([[0.18, -0.25], [0.2, 0.07]])
    step = 1e-6
    numeric = np.zeros_like(preferences)
    for k in range(2):
        shift = np.zeros_like(preferences)
        shift[:, k] = step
        numeric[:, k] = (
            family.log_behaviour(preferences + shift, actions)
            - family.log_behaviour(preferences - shift, actions)
        ) / (2 * step)
    assert np.allclose(family.log_gradient(preferences, actions), numeric, rtol=1e-6)


def test_gaussian_with_full_exploration_is_uniform_in_the_box():
    family = _family(epsilon=1.0)
    actions, stored = family.sample(np.full((20_000, 2), 0.9), np.random.default_rng(0))
    assert np.all((actions >= -1) & (actions <= 1))
    assert np.allclose(actions.mean(axis=0), 0.0, atol=0.02)
    assert np.allclose(actions.std(axis=0), 1 / np.sqrt(3), atol=0.01)
    assert np.all(stored == 0.25)


def test_centralised_labels_per_action_dimension_by_hand():
    rewards = np.array([1.0, -1.0])
    scores = [np.array([[2.0, -1.0], [0.5, 0.0]]), np.array([[1.0, 3.0]])]
    labels = centralised_labels(rewards, np.zeros(2), scores, baseline="mean")
    # R̄ = 0, M = 2: label = R_i / 2 · ∂ log β/∂Ψ_k.
    assert np.array_equal(labels[0], [[1.0, -0.5], [0.25, 0.0]])
    assert np.array_equal(labels[1], [[-0.5, -1.5]])


def test_continuous_ranking_labels_by_hand():
    rewards = np.array([0.2, -0.4, 0.5])
    scores = [np.array([[1.0, -2.0]]), np.array([[0.5, 0.5], [-1.0, 2.0]]), np.array([[3.0, 1.0]])]
    step_rewards = [np.array([-1e7]), np.array([-0.3, -5.0]), np.array([2.0])]
    labels = ranking_labels(rewards, np.zeros(3), None, step_rewards, scores)
    # Every L_i = 0: J_ij = 1, Jz_i = 3, and the likelihood term (times r_t) vanishes,
    # so the label is (3·R_i - Σ_j R_j)·∂ log π/∂Ψ_k whatever the step's reward.
    total = rewards.sum()
    for i in range(3):
        assert np.allclose(labels[i], (3 * rewards[i] - total) * scores[i], rtol=1e-15)


def _helicopter_trajectory(actions, states, total_reward_per_step, preferences=None):
    n = len(actions)
    return Trajectory(
        states=np.asarray(states, dtype=np.float64), actions=np.asarray(actions),
        behaviour_probs=np.ones(n), rewards=np.full(n, total_reward_per_step),
        terminated=True, truncated=False, goal_reached=False, horizon=6000,
        scoring=HOVERING_STEPS, preferences=preferences,
    )


def test_policyboost_labels_point_towards_the_actions_of_better_trajectories():
    learner = PolicyBoost()
    learner._continuous_policy(BOX.low, BOX.high)
    learner._label_unit = 0.0
    better = _helicopter_trajectory([[0.02, 0.01]], [[0.0]], -1.0)
    worse = _helicopter_trajectory([[0.03, -0.04], [-0.01, 0.02]], [[0.0], [1.0]], -2.0)
    labels = learner._labels([_Sample(better, None, 0), _Sample(worse, None, 0)])
    assert labels.shape == (3, 2)
    # Ψ = 0, so ∂ log π/∂Ψ_k = a_k/σ²: the better trajectory's labels have its actions'
    # signs, the worse one's the opposite; one largest magnitude over all of them.
    assert np.array_equal(np.sign(labels[0]), [1, 1])
    assert np.array_equal(np.sign(labels[1:]), -np.sign(worse.actions))
    assert np.abs(labels).max() == 1.0
    assert np.allclose(labels[1] / labels[0][0], [-3 / 2, 4 / 2])


def test_nppg_labels_are_reward_to_go_times_the_gaussian_gradient():
    family = _family()
    t = _helicopter_trajectory(
        [[0.1, 0.0], [0.0, -0.1]], [[0.0], [1.0]], -1.0, preferences=np.zeros((2, 2))
    )
    _, _, labels = nppg_examples([t], 1.0, family)
    assert labels.shape == (2, 2)
    reward_to_go = np.array([[-2.0], [-1.0]])
    assert np.allclose(labels, reward_to_go * family.gradient(t.preferences, t.actions))


class _Recording(PolicyBoost):
    """PolicyBoost that keeps the trajectories of each iteration."""

    def _update(self, sampled):
        self.sampled.append(sampled)
        return super()._update(sampled)


@pytest.mark.parametrize("sampling", ["greedy", "gibbs"])
def test_the_authors_sampler_is_uniform_before_the_first_tree(sampling):
    learner = _Recording(sampling=sampling, n_trajectories=10, min_leaf_fraction=0.25)
    learner.sampled = []
    learner.learn(HELICOPTER, 2, seed=0)
    first = np.concatenate([t.actions for t in learner.sampled[0]])
    second = learner.sampled[1]
    deviations = np.concatenate([t.actions - t.preferences for t in second])
    assert np.all(np.abs(first) <= 1.0)
    if sampling == "greedy":
        assert first.std() > 0.4  # uniform in [-1, 1]: 0.577
    else:
        assert first.std() < 0.08  # the Gaussian of width 0.05 around Ψ0 = 0
    assert 0.035 < deviations.std() < 0.065


def test_continuous_policyboost_saves_and_loads_exactly(tmp_path):
    learner = agents.make("policyboost", n_trajectories=8, min_leaf_fraction=0.25)
    learner.learn(HELICOPTER, 3, seed=1)
    assert isinstance(learner.potential, VectorTreePotential)
    assert learner.potential.n_trees == 3
    learner.save(tmp_path / "pb.json")
    loaded = agents.load(tmp_path / "pb.json")
    observations = np.random.default_rng(0).uniform(-1, 1, (64, 12))
    actions = np.random.default_rng(1).uniform(-1, 1, (64, 4))
    assert np.array_equal(loaded.act(observations, deterministic=True),
                          learner.act(observations, deterministic=True))
    assert np.array_equal(loaded.family.probabilities(loaded._preferences(observations), actions),
                          learner.family.probabilities(learner._preferences(observations), actions))
    with pytest.raises(TypeError, match="discrete actions only"):
        loaded.behaviour_probabilities(observations)


def test_linear_gaussian_reinforce_update_by_hand():
    family = _family(width=0.5)
    weights = np.zeros((2, 2))
    states = [np.array([[1.0], [2.0]]), np.array([[0.0]])]
    actions = [np.array([[0.5, 0.0], [0.0, -0.5]]), np.array([[0.25, 0.25]])]
    linear_gaussian_update(weights, family, states, actions, np.array([1.0, -1.0]), 0.5)
    # advantages ±1; score (a - 0)/σ² = 4a; φ = (s, 1); η/m = 0.25.
    first, second = ((4 * a).T @ linear_features(s) for a, s in zip(actions, states, strict=True))
    expected = 0.25 * (first - second)
    assert np.allclose(weights, expected, rtol=1e-15)


def test_reinforce_on_a_box_is_linear_gaussian_and_round_trips(tmp_path):
    learner = Reinforce(step_size=1e-3, n_trajectories=8)
    learner.learn(HELICOPTER, 3, seed=0)
    assert learner.weights.shape == (4, 13) and np.abs(learner.weights).sum() > 0
    learner.save(tmp_path / "rf.json")
    loaded = agents.load(tmp_path / "rf.json")
    observations = np.random.default_rng(0).uniform(-1, 1, (16, 12))
    assert np.array_equal(loaded.act(observations, deterministic=True),
                          learner.act(observations, deterministic=True))
    assert np.array_equal(loaded.weights, learner.weights)


def test_a_box_the_learners_cannot_cover_is_refused():
    env = gym.make_vec(HELICOPTER, num_envs=2)
    env.single_action_space = spaces.Box(-np.inf, np.inf, (4,))
    for learner in (PolicyBoost(n_trajectories=2), Reinforce(n_trajectories=2)):
        with pytest.raises(ValueError, match="bounded one-dimensional Box"):
            learner.learn(env, 1, seed=0)


@pytest.mark.slow
def test_policyboost_learns_to_hover_longer():
    """The plain constructor, the default configuration, on the helicopter (issue: from
    about 6 hovering steps to at least 30 within 15 iterations, fixed seed; the authors'
    code does that in 5). Measured: 84 at iteration 15, where leaves of the discrete
    policy's 0.2% hovered 8."""
    learner = agents.make("policyboost")
    history = learner.learn(HELICOPTER, 15, seed=0)
    assert history[0].mean_metric < 10
    assert max(r.mean_metric for r in history) >= 30


def test_sarsa_chooses_among_an_action_set_on_a_box(tmp_path):
    with pytest.raises(ValueError, match="pass action_set"):
        agents.make("sarsa", order=1, n_trajectories=1).learn(HELICOPTER, 1, seed=0)
    with pytest.raises(ValueError, match=r"invalid action_set\[1\] \[0.0, 0.0, 0.0, 1.5\]"):
        agents.make("sarsa", order=1, action_set=[[0.0] * 4, [0, 0, 0, 1.5]]).learn(
            HELICOPTER, 1, seed=0
        )
    with pytest.raises(ValueError, match="invalid action_set"):
        agents.make("sarsa", action_set=[[0.0, 1.0], [0.5]])
    learner = agents.make("sarsa", config="tuned", env_id=HELICOPTER, n_trajectories=2)
    assert learner.order == 1 and len(learner.action_set) == 9
    history = learner.learn(HELICOPTER, 1, seed=0)
    assert history[0].mean_metric > 50  # the trim alone hovers for about 180 steps
    chosen = learner.act(np.zeros((3, 12)), deterministic=True)
    assert chosen.shape == (3, 4)
    assert all(list(row) in learner.action_set for row in chosen.tolist())
    learner.save(tmp_path / "sarsa.json")
    loaded = agents.load(tmp_path / "sarsa.json")
    observations = np.random.default_rng(0).uniform(-1, 1, (8, 12))
    assert np.array_equal(loaded.act(observations, deterministic=True),
                          learner.act(observations, deterministic=True))
