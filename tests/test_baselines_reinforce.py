"""Tabular REINFORCE: the grid, the update by hand, a two-armed bandit, learning."""

import gymnasium as gym
import numpy as np
import pytest

import pb_envs  # noqa: F401  (registers the env ids)
from agents.reinforce import Grid, Reinforce, reinforce_update


class TwoArmedBandit(gym.vector.VectorEnv):
    """One-step episodes; arm 1 pays N(0.5, 0.5), arm 0 pays N(0, 0.5)."""

    max_episode_steps = 1

    def __init__(self, num_envs: int):
        self.num_envs = num_envs
        self.single_observation_space = gym.spaces.Box(0.0, 1.0, (1,), np.float64)
        self.single_action_space = gym.spaces.Discrete(2)
        self.observation_space = gym.vector.utils.batch_space(
            self.single_observation_space, num_envs
        )
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        self.rng = np.random.default_rng(0)

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        return np.zeros((self.num_envs, 1)), {}

    def step(self, actions):
        rewards = 0.5 * np.asarray(actions) + self.rng.normal(0.0, 0.5, self.num_envs)
        done = np.ones(self.num_envs, dtype=np.bool_)
        return np.zeros((self.num_envs, 1)), rewards, done, ~done, {}


def test_reinforce_converges_to_the_better_arm_of_a_bandit():
    learner = Reinforce(step_size=1.0, n_trajectories=20, bins=1)
    history = learner.learn(TwoArmedBandit(20), 300, seed=0)
    assert learner.behaviour_probabilities(np.zeros((1, 1)))[0, 1] > 0.95
    assert np.mean([r.mean_return for r in history[-20:]]) > 0.4  # the better arm pays 0.5


def test_update_equals_the_formula_by_hand():
    preferences = np.zeros((2, 2))
    preferences[1] = [0.0, np.log(3.0)]  # π = (1/4, 3/4) in cell 1
    cells = [np.array([0, 1]), np.array([1])]
    actions = [np.array([1, 0]), np.array([1])]
    rewards = np.array([0.2, -0.4])  # b = -0.1: advantages 0.3 and -0.3
    reinforce_update(preferences, cells, actions, rewards, step_size=0.5, epsilon=0.0)
    factor = 0.5 / 2
    expected = np.array([
        [factor * 0.3 * (0 - 0.5), factor * 0.3 * (1 - 0.5)],
        [factor * (0.3 * (1 - 0.25) - 0.3 * (0 - 0.25)),
         np.log(3.0) + factor * (0.3 * (0 - 0.75) - 0.3 * (1 - 0.75))],
    ])
    assert np.allclose(preferences, expected, rtol=0, atol=1e-15)


def test_grid_cells_cover_the_bounds_and_clip():
    grid = Grid([-1.2, -0.07], [0.6, 0.07], bins=10)
    cells = grid.cells(np.array([[-1.2, -0.07], [0.6, 0.07], [-1.19, 0.069], [5.0, -1.0]]))
    assert cells.tolist() == [0, 99, 90, 9]
    assert grid.n_cells == 100
    corridor = Grid([-1.0], [11.0], bins=10)
    assert corridor.cells(np.array([[4.999], [5.0]])).tolist() == [4, 5]


@pytest.mark.slow
def test_reinforce_learns_corridor_and_mountain_car(tmp_path):
    """Paper protocol (a fresh start every episode).

    Corridor, the paper's η = 0.1, ε = 0: 30 iterations of m = 10; random walks take
    about 170 of the 200 steps: the last 5 iterations must average under 120.
    Mountain Car: 30 iterations of m = 10 with η = 1, since at the paper's η = 0.1 the
    first goal-reaching trajectories (iteration 8 here) move the table ten times less
    and the CI budget ends before it shows (the benchmark runs η = 0.1); a random policy
    never reaches the goal in 2000 steps: the last 5 iterations must average under 1000.
    """
    corridor = Reinforce(n_trajectories=10)
    history = corridor.learn("CorridorWorld-PB-v0", 30, seed=0)
    assert np.mean([r.mean_steps for r in history[-5:]]) < 120
    car = Reinforce(step_size=1.0, n_trajectories=10)
    history = car.learn("MountainCar-PB-v0", 30, seed=0)
    assert np.mean([r.mean_steps for r in history[-5:]]) < 1000
    car.save(tmp_path / "reinforce.json")
    loaded = Reinforce.load(tmp_path / "reinforce.json")
    states = np.random.default_rng(0).uniform([-1.2, -0.07], [0.6, 0.07], size=(100, 2))
    assert np.array_equal(
        loaded.behaviour_probabilities(states), car.behaviour_probabilities(states)
    )
