"""PolicyBoost on Ms. Pac-Man with the shipped demonstrations (paper section 3.5): the demos
start in Pool_best, the pool keeps the best trajectories, and the demos shape the policy."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import agents
import demos
import pb_envs


def _junction_env(m):
    return gym.make_vec(
        pb_envs.PACMAN_ID, num_envs=m, decision="junction", autoreset_mode=AutoresetMode.DISABLED
    )


@pytest.fixture(scope="module")
def shipped():
    return demos.load(demos.SHIPPED_DEMOS, decision="junction")


class _Recording(agents.PolicyBoost):
    """PolicyBoost that keeps each iteration's sampled trajectories."""

    def _update(self, sampled):
        self.sampled.append(sampled)
        return super()._update(sampled)


def test_pool_best_starts_with_the_demos_and_keeps_the_best_trajectories(shipped):
    learner = _Recording(n_trajectories=8, pool_best=12, demonstrations=shipped)
    learner.sampled = []
    learner.learn(_junction_env(8), 2, seed=0)
    pooled = learner._best.items
    # After line 8 the pool holds exactly the 12 best of the demos and everything sampled.
    candidates = [t.trajectory_reward for t in shipped] + [
        t.trajectory_reward for batch in learner.sampled for t in batch
    ]
    assert sorted(s.trajectory.trajectory_reward for s in pooled) == sorted(candidates)[-12:]
    # The demos score far above the first random games, so they are all still there.
    assert sum(s.demonstration for s in pooled) == len(shipped)


@pytest.mark.slow
def test_the_demonstrations_shape_the_policy(shipped):
    """After 4 iterations with the demos in Pool_best, the greedy policy takes the demos'
    move at their junctions clearly more often than without them (chance: about 1/4)."""
    states = np.concatenate([t.states for t in shipped])
    moves = np.concatenate([t.actions for t in shipped])

    def agreement(with_demos):
        params = {"demonstrations": shipped} if with_demos else {}
        learner = agents.make("policyboost", n_trajectories=10, **params)
        learner.learn(_junction_env(10), 4, seed=0)
        return float(np.mean(learner.act(states, deterministic=True) == moves))

    with_demos, without = agreement(True), agreement(False)
    assert with_demos > 0.32
    assert with_demos > without + 0.05
