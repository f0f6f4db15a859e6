"""NPPG: the point-wise gradient labels by hand, step sizes, learning, persistence."""

import math

import numpy as np
import pytest

import pb_envs  # noqa: F401  (registers the env ids)
from agents.nppg import NPPG, nppg_examples, reward_to_go
from agents.policies import GibbsFamily
from pb_core.trajectory import Trajectory


def _trajectory(rewards, actions, preferences, horizon, reached):
    n = len(rewards)
    return Trajectory(
        states=np.arange(n, dtype=np.float64)[:, None], actions=np.array(actions),
        behaviour_probs=np.full(n, 0.5), rewards=np.array(rewards, dtype=np.float64),
        terminated=reached, truncated=not reached, goal_reached=reached, horizon=horizon,
        preferences=np.array(preferences),
    )


def test_labels_on_a_hand_made_batch_equal_the_formula():
    log3 = math.log(3.0)
    # Horizon 4, stationary rate 0.5: the last 2 steps of each trajectory.
    long = _trajectory([-1, -1, -1, -1], [0, 1, 1, 0],
                       [[0, 0], [0, 0], [0, log3], [log3, 0]], horizon=4, reached=False)
    short = _trajectory([1], [1], [[0, log3]], horizon=4, reached=True)
    states, actions, labels = nppg_examples([long, short], 0.5, GibbsFamily(0.0))
    assert states[:, 0].tolist() == [2, 3, 0]
    assert actions.tolist() == [1, 0, 1]
    # Q̂ = reward-to-go: -2 and -1 at steps 2 and 3; +1 for the one-step trajectory.
    # π(a_t|s_t) = 3/4 for each of the three: π(1 - π) = 3/16.
    assert np.allclose(labels, [-2 * 3 / 16, -1 * 3 / 16, 1 * 3 / 16], rtol=0, atol=1e-15)


def test_reward_to_go_is_undiscounted():
    assert reward_to_go(np.array([-1.0, -1.0, 1.0])).tolist() == [-1.0, 0.0, 1.0]


def test_step_sizes_shrink_as_one_over_root_t():
    learner = NPPG(step_size=0.3, n_trajectories=3)
    seen = []
    original = learner._fit_tree

    def spy(*args, step_size, seed):
        seen.append(step_size)
        return original(*args, step_size=step_size, seed=seed)

    learner._fit_tree = spy
    learner.learn("CorridorWorld-PB-v0", 4, seed=0)
    assert seen == pytest.approx([0.3 / math.sqrt(t) for t in range(1, 5)], rel=1e-15)


@pytest.mark.slow
def test_nppg_learns_corridor_and_mountain_car(tmp_path):
    """Paper protocol (a fresh start every episode), the paper's tuned settings.

    Corridor (η = 0.05, ε = 0.1, rate 0.5): 30 iterations of m = 20; random walks take
    about 170 of the 200 steps: the last 5 iterations must average under 130.
    Mountain Car (η = 0.1, ε = 0.2, rate 0.7): 8 iterations of m = 10. NPPG improves and
    then falls back (the paper's point about it), so the check is on the best
    iteration: a random policy never reaches the goal in 2000 steps, the best iteration
    must average under 1300.
    """
    corridor = NPPG(step_size=0.05, epsilon=0.1, stationary_rate=0.5, n_trajectories=20)
    history = corridor.learn("CorridorWorld-PB-v0", 30, seed=0)
    assert np.mean([r.mean_steps for r in history[-5:]]) < 130
    car = NPPG(n_trajectories=10)
    history = car.learn("MountainCar-PB-v0", 8, seed=0)
    assert min(r.mean_steps for r in history) < 1300
    car.save(tmp_path / "nppg.json")
    loaded = NPPG.load(tmp_path / "nppg.json")
    states = np.random.default_rng(0).uniform([-1.2, -0.07], [0.6, 0.07], size=(100, 2))
    assert np.array_equal(
        loaded.behaviour_probabilities(states), car.behaviour_probabilities(states)
    )
    assert loaded.potential.n_trees == 8
