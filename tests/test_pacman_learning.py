"""PolicyBoost on Ms. Pac-Man with the shipped demonstrations (paper section 3.5): the demos
start in Pool_best, the pool keeps the best trajectories, the demos shape the policy, and
a short run improves on random play."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import agents
import demos
import pb_envs
from pb_bench.running.evaluation import controller_policy, evaluate, learner_policy


def _junction_env(m):
    return gym.make_vec(
        pb_envs.PACMAN_ID, num_envs=m, decision="junction", autoreset_mode=AutoresetMode.DISABLED
    )


@pytest.fixture(scope="module")
def shipped():
    return demos.load(demos.SHIPPED_DEMOS, decision="junction")


@pytest.mark.slow
def test_pool_best_starts_with_the_demos_and_keeps_the_best_trajectories(shipped):
    learner = agents.make("policyboost", n_trajectories=8, pool_best=12, demonstrations=shipped)
    sampled = []
    learner.learn(_junction_env(8), 2, seed=0,
                  callback=lambda record, trained: sampled.append(trained.last_sample))
    pooled = learner._best.items
    # After line 8 the pool holds exactly the 12 best of the demos and everything sampled.
    candidates = [t.trajectory_reward for t in shipped] + [
        t.trajectory_reward for batch in sampled for t in batch
    ]
    assert sorted(s.trajectory.trajectory_reward for s in pooled) == sorted(candidates)[-12:]
    # The demos score far above the first random games, so they are all still there.
    assert sum(s.demonstration for s in pooled) == len(shipped)


@pytest.mark.slow
def test_the_demonstrations_shape_the_policy(shipped):
    """After 4 iterations with the demos in Pool_best, the greedy policy takes the demos'
    move at their junctions clearly more often than without them. Ties between moves of
    maximal preference are broken uniformly at random (``protocol.md``), so chance is
    1/5: measured, 0.30 with the demos and 0.20 without, where every state is still a
    tie; at the 10% of the states where the demos' policy has decided (no tie), it takes
    their move 70% of the time. (Under the old first-maximiser rule chance was the share
    of UP among the demos' moves, 0.26, and the same policies scored 0.34 and 0.26.)"""
    states = np.concatenate([t.states for t in shipped])
    moves = np.concatenate([t.actions for t in shipped])
    tie_uniforms = np.random.default_rng(0).random(len(states))

    def agreement(with_demos):
        params = {"demonstrations": shipped} if with_demos else {}
        learner = agents.make("policyboost", n_trajectories=10, **params)
        learner.learn(_junction_env(10), 4, seed=0)
        actions, tied = learner.greedy(states, tie_uniforms)
        agrees = actions == moves
        return float(agrees.mean()), float(agrees[~tied].mean()) if (~tied).any() else None

    (with_demos, decided), (without, _) = agreement(True), agreement(False)
    chance = 1 / 5
    assert with_demos > 1.25 * chance
    assert with_demos > without + 0.05
    assert decided is not None and decided > 0.5


@pytest.mark.slow
def test_a_short_run_with_the_demonstrations_improves_on_random_play(shipped):
    """10 iterations of m = 20 with the demos (seed 0): the learned policy, as sampled,
    scores more than 10% above uniformly random junction play over the same 60 held-out
    games (measured: 1,706 against 1,391; without the demos 1,542, too close to call)."""
    learner = agents.make("policyboost", config="default", n_trajectories=20,
                          demonstrations=shipped)
    learner.learn(_junction_env(20), 10, seed=0)
    games = {"env_id": pb_envs.PACMAN_ID, "env_kwargs": {"decision": "junction"},
             "episodes": 60, "seed": 2_000_000}
    learned = evaluate(**games, make_decide=learner_policy(learner), modes=("stochastic",))
    random = evaluate(**games, make_decide=controller_policy("random", pb_envs.PACMAN_ID),
                      modes=("greedy",))
    assert learned["stochastic"]["mean"] > 1.1 * random["greedy"]["mean"]
