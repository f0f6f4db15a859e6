"""PolicyBoost learns with its default configuration: floors a broken learner cannot reach.

A learner that does not learn stays near the horizon (200 steps for Corridor World,
2000 for Mountain Car and Acrobot); these floors are far below that, and far above the
optimum (about 23, 86 and 54 steps), so they test learning, not tuning.
"""

import itertools

import gymnasium as gym
import numpy as np
import pytest

import agents
import pb_envs  # noqa: F401  (registers the env ids)
from agents import PolicyBoost


@pytest.mark.slow
@pytest.mark.parametrize(
    ("env_id", "iterations", "floor", "seeds"),
    [
        # Corridor World is noisy and fast: the median of five seeds (one of them, seed 0,
        # settles at about 50 steps with the default configuration).
        ("CorridorWorld-PB-v0", 30, 40.0, range(5)),
        ("MountainCar-PB-v0", 60, 600.0, [0]),
        ("Acrobot-PB-v0", 60, 600.0, [0]),
    ],
)
def test_default_policyboost_learns(env_id, iterations, floor, seeds):
    histories = [PolicyBoost().learn(env_id, iterations=iterations, seed=s) for s in seeds]
    final = float(np.median([h[-1].mean_steps for h in histories]))
    assert final <= floor, [[round(r.mean_steps) for r in h] for h in histories]
    for history in histories:
        # It got there by learning: the first iteration's random policy was far worse.
        assert history[0].mean_steps > 1.5 * final
        assert [r.iteration for r in history] == list(range(1, iterations + 1))
        assert all(b.env_steps > a.env_steps for a, b in itertools.pairwise(history))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("env_id", "m", "iterations", "floor"),
    [
        ("CorridorWorld-PB-v0", 30, 10, 100.0),
        ("MountainCar-PB-v0", 50, 15, 300.0),
        ("Acrobot-PB-v0", 50, 20, 450.0),
    ],
)
def test_the_authors_configuration_learns_fast_from_one_fixed_start(env_id, m, iterations, floor):
    """The authors' protocol (one start state per run) and configuration: their code
    reached about 164, 102 and 24 steps by iterations 12-13, 19 and 9-13."""
    env = gym.make_vec(env_id, num_envs=m, fixed_start=True, autoreset_mode="Disabled")
    learner = agents.make("policyboost", config="authors", n_trajectories=m)
    history = learner.learn(env, iterations=iterations, seed=0)
    assert history[-1].mean_steps <= floor, [round(r.mean_steps) for r in history]
    assert history[0].mean_steps > 1.5 * history[-1].mean_steps
