"""The review's bugs under every learner: evaluation never perturbs training, a learner
refuses an env it cannot represent, a game over is not a goal, rollout seeds split."""

import time

import gymnasium as gym
import numpy as np
import pytest

import agents
import pb_envs
from agents.episodes import make_vector_env, run_episodes
from pb_bench.commands.rollout import rollout, rollout_seeds
from pb_core.scoring import GAME_SCORE


@pytest.mark.parametrize(
    ("name", "params"),
    [("policyboost", {"n_trajectories": 10}), ("reinforce", {"n_trajectories": 10}),
     ("sarsa", {"n_trajectories": 3}), ("lspi", {"n_trajectories": 5})],
)
def test_a_callback_that_acts_leaves_training_bit_identical(name, params):
    probe = np.linspace(0.0, 10.0, 8)[:, None]

    def evaluate(record, learner):
        learner.act(probe)  # stochastic: draws from the learner's own evaluation stream
        learner.act(probe, deterministic=True)

    plain = agents.make(name, **params).learn("CorridorWorld-PB-v0", 4, seed=1)
    watched = agents.make(name, **params).learn(
        "CorridorWorld-PB-v0", 4, seed=1, callback=evaluate
    )
    strip = lambda h: [(r.env_steps, r.mean_steps, r.mean_trajectory_reward) for r in h]  # noqa: E731
    assert strip(plain) == strip(watched)



@pytest.mark.parametrize(
    ("name", "params", "rows"),
    [("policyboost", {"n_trajectories": 6}, 6), ("nppg", {"n_trajectories": 4}, 4),
     ("sarsa", {"n_trajectories": 3}, 1)],
)
def test_the_callback_reads_the_iterations_sample(name, params, rows):
    learner = agents.make(name, **params)
    assert learner.num_envs == rows and learner.last_sample is None
    seen = []

    def watch(record, trained):
        sample = trained.last_sample
        seen.append(sample)
        assert len(sample) == params["n_trajectories"]
        assert np.mean([t.length for t in sample]) == record.mean_steps
        assert np.mean([t.trajectory_reward for t in sample]) == record.mean_trajectory_reward

    learner.learn("CorridorWorld-PB-v0", 3, seed=2, callback=watch)
    assert len(seen) == 3 and seen[0] is not seen[1] and learner.last_sample is seen[-1]

def test_act_without_a_generator_is_reproducible_after_learn():
    probe = np.full((50, 1), 5.0)
    draws = []
    for _ in range(2):
        learner = agents.make("policyboost", n_trajectories=5, epsilon=0.5)
        learner.learn("CorridorWorld-PB-v0", 2, seed=3)
        draws.append(learner.act(probe))
    assert np.array_equal(*draws)


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("reinforce", r"10 bins over 25 observation dimensions and 5 actions make 5e\+25 table "
                      r"entries, expected at most 10,000,000"),
        ("sarsa", r"order 3 over 25 dimensions makes 1.13e\+15 features, expected at most "
                  r"1,000,000"),
        ("lspi", r"order 3 over 25 dimensions makes 1.13e\+15 features"),
    ],
)
def test_a_learner_refuses_an_env_too_large_for_its_representation(name, message):
    clock = time.perf_counter()
    with pytest.raises(ValueError, match=message):
        agents.make(name, n_trajectories=2).learn(pb_envs.PACMAN_ID, 1, seed=0)
    assert time.perf_counter() - clock < 5.0  # refused up front, not after building it


def test_lspi_refuses_a_system_it_cannot_hold():
    message = r"4096 features × 3 actions make an LSTDQ system of size 12,288 \(1.1 GiB\)"
    with pytest.raises(ValueError, match=message):
        agents.make("lspi", order=7, n_trajectories=2).learn("Acrobot-PB-v0", 1, seed=0)


@pytest.mark.slow
def test_a_pacman_game_over_is_not_a_goal():
    env = make_vector_env(pb_envs.PACMAN_ID, 30)
    assert env.metadata["episode_scoring"] == GAME_SCORE
    rng = np.random.default_rng(0)
    games = run_episodes(env, lambda o, rows: (rng.integers(0, 5, len(o)), None, None), 30, seed=0)
    # Random play almost never clears the level (0% of 1,000 games in the reference
    # benchmark): every one of these games ended by a game over or the level clock.
    assert all(not g.goal_reached for g in games)
    assert sum(g.terminated for g in games) >= 20
    for g in games:
        assert g.headline == g.total_return
        assert g.trajectory_reward == pytest.approx(g.total_return / g.horizon)


def test_rollout_seeds_the_env_and_the_controller_apart():
    env_seed, controller_seed = rollout_seeds(1)
    assert env_seed != controller_seed
    # The random controller's moves are not the env's start draws replayed.
    starts = gym.make_vec("CorridorWorld-PB-v0", num_envs=6).reset(seed=env_seed)[0]
    episodes = rollout("CorridorWorld-PB-v0", "random", 6, seed=1, num_envs=6)
    assert np.array_equal([t.states[0] for t in episodes], starts)
    moves = np.random.default_rng(controller_seed).integers(0, 2, size=6)
    assert [int(t.actions[0]) for t in episodes] == moves.tolist()
    assert rollout("CorridorWorld-PB-v0", "random", 6, seed=1, num_envs=6)[3].length == (
        episodes[3].length
    )


@pytest.mark.slow
def test_rollout_runs_the_pacman_controllers_on_the_running_rows():
    # 7 games on 3 rows: rows finish at different times, so the controllers are asked
    # about a subset of the env's games and must read exactly those.
    games = rollout(pb_envs.PACMAN_ID, "greedy", 7, seed=0, num_envs=3)
    assert len(games) == 7
    scores = [g.headline for g in games]
    # The greedy controller scores about 2,750 (1,000 games in the reference benchmark).
    assert 1500 < np.mean(scores) < 4000 and all(g.terminated or g.truncated for g in games)
