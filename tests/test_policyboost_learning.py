"""PolicyBoost learns with its default configuration: floors a broken learner cannot reach.

A learner that does not learn stays near the horizon (200 steps for Corridor World,
2000 for Mountain Car and Acrobot); these floors are far below that, and far above the
optimum (about 23, 86 and 54 steps), so they test learning, not tuning.
"""

import itertools

import pytest

import pb_envs  # noqa: F401  (registers the env ids)
from agents import PolicyBoost


@pytest.mark.slow
@pytest.mark.parametrize(
    ("env_id", "iterations", "floor"),
    [
        ("CorridorWorld-PB-v0", 30, 40.0),
        ("MountainCar-PB-v0", 60, 600.0),
        ("Acrobot-PB-v0", 60, 600.0),
    ],
)
def test_default_policyboost_learns(env_id, iterations, floor):
    history = PolicyBoost().learn(env_id, iterations=iterations, seed=0)
    final = history[-1]
    assert final.mean_steps <= floor, [round(r.mean_steps) for r in history]
    # It got there by learning: the first iteration's random policy was far worse.
    assert history[0].mean_steps > 1.5 * final.mean_steps
    assert [r.iteration for r in history] == list(range(1, iterations + 1))
    assert all(b.env_steps > a.env_steps for a, b in itertools.pairwise(history))
