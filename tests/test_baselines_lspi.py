"""LSPI: LSTDQ against closed-form Q-values, transitions, learning, persistence."""

import numpy as np
import pytest

import pb_envs  # noqa: F401  (registers the env ids)
from agents.lspi import LSPI, _SampleSet, lstdq, transitions
from pb_core.trajectory import Trajectory

N_STATES = 4  # states 0..3 of the chain; moving right from 3 exits (terminal)


def _chain_samples():
    """Every (s, a) of a deterministic chain once: right s → s+1, left s → max(s-1, 0).

    Reward -1 per step; right from the last state exits. Tabular features (one-hot
    state), so LSTDQ is exact.
    """
    features, actions, rewards, next_features, terminal = [], [], [], [], []
    eye = np.eye(N_STATES)
    for s in range(N_STATES):
        for a, s_next in ((0, max(s - 1, 0)), (1, s + 1)):
            features.append(eye[s])
            actions.append(a)
            rewards.append(-1.0)
            exits = s_next == N_STATES
            next_features.append(np.zeros(N_STATES) if exits else eye[s_next])
            terminal.append(exits)
    return (np.array(features), np.array(actions), np.array(rewards),
            np.array(next_features), np.array(terminal))


@pytest.mark.parametrize("discount", [1.0, 0.9])
def test_lstdq_gives_the_closed_form_q_values_of_a_chain(discount):
    features, actions, rewards, next_features, terminal = _chain_samples()
    next_actions = np.ones(len(actions), dtype=np.int64)  # π = always right
    weights = lstdq(features, actions, rewards, next_features, next_actions, terminal,
                    n_actions=2, discount=discount, ridge=0.0)
    # Q(s, right) = -(1 + γ + ... + γ^(3 - s)): 4 - s steps to the exit.
    right = np.array([-sum(discount**k for k in range(N_STATES - s)) for s in range(N_STATES)])
    # Q(s, left) = -1 + γ Q(max(s - 1, 0), right).
    left = np.array([-1.0 + discount * right[max(s - 1, 0)] for s in range(N_STATES)])
    assert np.allclose(weights[1], right, rtol=0, atol=1e-8)
    assert np.allclose(weights[0], left, rtol=0, atol=1e-8)


def test_lstdq_ridge_only_shrinks_slightly():
    features, actions, rewards, next_features, terminal = _chain_samples()
    next_actions = np.ones(len(actions), dtype=np.int64)
    exact = lstdq(features, actions, rewards, next_features, next_actions, terminal, 2, 1.0, 0.0)
    ridged = lstdq(features, actions, rewards, next_features, next_actions, terminal, 2, 1.0, 1e-4)
    assert np.allclose(ridged, exact, rtol=1e-2, atol=0) and not np.array_equal(ridged, exact)
    # Ridge shrinks: every value moves towards 0.
    assert (np.abs(ridged) < np.abs(exact)).all()


def test_transitions_end_at_the_goal_and_drop_the_truncated_last_step():
    def trajectory(n, reached):
        return Trajectory(
            states=np.arange(n, dtype=np.float64)[:, None], actions=np.arange(n) % 2,
            behaviour_probs=np.ones(n), rewards=-np.ones(n), terminated=reached,
            truncated=not reached, goal_reached=reached, horizon=5,
        )

    columns = transitions([trajectory(3, True), trajectory(5, False)])
    assert columns["states"][:, 0].tolist() == [0, 1, 2, 0, 1, 2, 3]
    assert columns["next_states"][:, 0].tolist() == [1, 2, 2, 1, 2, 3, 4]
    assert columns["terminal"].tolist() == [False, False, True, False, False, False, False]
    assert columns["actions"].tolist() == [0, 1, 0, 0, 1, 0, 1]


@pytest.mark.slow
def test_lspi_learns_corridor_and_mountain_car(tmp_path):
    """Paper protocol (a fresh start every episode), the paper's γ = 1 and ε = 0.01.

    Corridor: 20 iterations of m = 5; random walks take about 170 of the 200 steps,
    the optimum 23: the last 5 iterations must average under 60. Mountain Car: 10
    iterations of m = 5; a random policy never reaches the goal in 2000 steps, the
    optimum takes 86: the last 3 iterations must average under 400.
    """
    corridor = LSPI(n_trajectories=5)
    history = corridor.learn("CorridorWorld-PB-v0", 20, seed=0)
    assert np.mean([r.mean_steps for r in history[-5:]]) < 60
    car = LSPI(n_trajectories=5)
    history = car.learn("MountainCar-PB-v0", 10, seed=0)
    assert np.mean([r.mean_steps for r in history[-3:]]) < 400
    assert min(car.policy_iterations) >= 1 and max(car.policy_iterations) <= 10
    car.save(tmp_path / "lspi.json")
    loaded = LSPI.load(tmp_path / "lspi.json")
    states = np.random.default_rng(0).uniform([-1.2, -0.07], [0.6, 0.07], size=(100, 2))
    assert np.array_equal(
        loaded.behaviour_probabilities(states), car.behaviour_probabilities(states)
    )
    assert loaded.policy_iterations == car.policy_iterations


def test_sample_cap_keeps_the_newest_transitions():
    samples = _SampleSet(5)
    samples.add({"actions": np.arange(3), "features": np.arange(6.0).reshape(3, 2)})
    samples.add({"actions": np.arange(3, 7), "features": np.arange(6.0, 14.0).reshape(4, 2)})
    assert len(samples) == 5
    assert samples.columns["actions"].tolist() == [2, 3, 4, 5, 6]
    assert samples.columns["features"][0].tolist() == [4.0, 5.0]
    learner = LSPI(n_trajectories=4, max_samples=300)
    seen = []
    learner.learn("CorridorWorld-PB-v0", 3, seed=4, callback=lambda r, _: seen.append(r))
    assert learner.q.weights.shape == (2, 4)
    assert len(learner.policy_iterations) == len(seen) == 3
