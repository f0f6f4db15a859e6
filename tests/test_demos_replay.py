"""Replaying demonstrations: the shipped Ms. Pac-Man demos in every configuration, the
junction cut, the classic envs, and the trajectories as PolicyBoost's demonstrations."""

from __future__ import annotations

import itertools

import gymnasium as gym
import numpy as np
import pytest
from demo_helpers import corridor_episode

import demos
import pb_envs
from demos.format import read, save
from demos.scripted import scripted_episode
from demos.shipped import EPISODES, WRONG_TURN_PROBABILITY, scripted_episodes
from pb_core.scoring import GAME_SCORE, STEPS_TO_GOAL
from pb_core.trajectory import Trajectory
from pb_envs.pacman.maze import NEUTRAL
from pb_envs.pacman.play import ends_junction_step
from pb_envs.pacman.tables import tables


@pytest.fixture(scope="module")
def shipped():
    return read(demos.SHIPPED_DEMOS)


@pytest.fixture(scope="module")
def features_ticks():
    return demos.load(demos.SHIPPED_DEMOS, obs_type="features", decision="tick")


@pytest.fixture(scope="module")
def features_junctions():
    return demos.load(demos.SHIPPED_DEMOS, obs_type="features", decision="junction")


def test_the_shipped_demos_are_ten_honestly_labelled_first_level_games(shipped):
    assert len(shipped) == EPISODES == 10
    for episode in shipped:
        assert episode.env_id == pb_envs.PACMAN_ID
        assert episode.env_kwargs == {"obs_type": "features", "decision": "tick",
                                      "ghosts": "random"}
        assert episode.source.startswith("scripted, not human: the starter controller")
        assert episode.details["wrong_turn_probability"] == WRONG_TURN_PROBABILITY
        assert episode.terminated or episode.truncated
        assert 0 < episode.score <= 14_400 and episode.length <= 4000
    # The probabilities are those of the documented rule: below 1 only at decision points.
    chances = np.concatenate([e.probabilities for e in shipped])
    assert set(np.unique(chances).round(6)) == {0.04, 0.84, 1.0}
    assert demos.SHIPPED_DEMOS.stat().st_size < 50_000


@pytest.mark.slow
def test_the_shipped_demos_regenerate_exactly(shipped):
    fresh = scripted_episodes()
    for a, b in zip(shipped, fresh, strict=True):
        assert a.seed == b.seed and a.score == b.score
        np.testing.assert_array_equal(a.actions, b.actions)
        np.testing.assert_array_equal(a.probabilities, b.probabilities)


def check_trajectories(trajectories, shipped, shape, dtype):
    assert len(trajectories) == len(shipped)
    for trajectory, episode in zip(trajectories, shipped, strict=True):
        assert isinstance(trajectory, Trajectory)
        n = trajectory.length
        assert trajectory.states.shape == (n, *shape) and trajectory.states.dtype == dtype
        assert trajectory.actions.shape == (n,) and trajectory.actions.dtype == np.int64
        assert trajectory.rewards.shape == (n,) and trajectory.rewards.dtype == np.float64
        assert trajectory.behaviour_probs.shape == (n,)
        assert ((trajectory.actions >= 0) & (trajectory.actions <= 4)).all()
        assert trajectory.total_return == trajectory.headline == episode.score
        assert trajectory.goal_reached == episode.goal_reached
        assert (trajectory.terminated, trajectory.truncated) == (
            episode.terminated, episode.truncated
        )
        assert trajectory.horizon == 4000 and trajectory.scoring is GAME_SCORE
        assert trajectory.trajectory_reward == episode.score / 4000


@pytest.mark.slow
def test_shipped_demos_in_tick_features(features_ticks, shipped):
    check_trajectories(features_ticks, shipped, (25,), np.float32)
    for trajectory, episode in zip(features_ticks, shipped, strict=True):
        np.testing.assert_array_equal(trajectory.actions, episode.actions)
        np.testing.assert_array_equal(trajectory.behaviour_probs, episode.probabilities)
        assert trajectory.length == episode.length
    # The regenerated observations are the env's: the start state's features.
    env = gym.make(pb_envs.PACMAN_ID)
    np.testing.assert_array_equal(features_ticks[0].states[0], env.reset(seed=0)[0])


@pytest.mark.slow
def test_shipped_demos_in_junction_features(features_junctions, features_ticks, shipped):
    check_trajectories(features_junctions, shipped, (25,), np.float32)
    for junctions, ticks, episode in zip(features_junctions, features_ticks, shipped,
                                         strict=True):
        assert junctions.length < ticks.length / 5  # corridors are long
        # Each junction state is the tick state of a decision point, found in order.
        decision_ticks = decision_points(episode)
        assert len(decision_ticks) == junctions.length
        np.testing.assert_array_equal(junctions.states, ticks.states[decision_ticks])
        np.testing.assert_array_equal(junctions.behaviour_probs,
                                      episode.probabilities[decision_ticks])
        # The rewards of the ticks between decision points add up.
        bounds = np.append(decision_ticks, ticks.length)
        sums = [ticks.rewards[a:b].sum() for a, b in itertools.pairwise(bounds)]
        np.testing.assert_array_equal(junctions.rewards, sums)


def decision_points(episode):
    """The ticks at which a junction env would ask for a move, by replaying the game."""
    env = gym.make(pb_envs.PACMAN_ID, decision="tick")
    env.reset(seed=episode.seed)
    points, at_decision = [], True
    for tick, action in enumerate(episode.actions.tolist()):
        if at_decision:
            points.append(tick)
        *_, info = env.step(action)
        at_decision = bool(ends_junction_step(env.unwrapped.game,
                                              np.array([info["life_lost"]]))[0])
    return np.array(points)


@pytest.mark.slow
@pytest.mark.parametrize("decision", ["tick", "junction"])
def test_shipped_demos_in_grid(decision, features_ticks, features_junctions, shipped):
    grids = demos.load(demos.SHIPPED_DEMOS, obs_type="grid", decision=decision)
    check_trajectories(grids, shipped, (9, 31, 28), np.uint8)
    same_steps = features_ticks if decision == "tick" else features_junctions
    for grid, features in zip(grids, same_steps, strict=True):
        np.testing.assert_array_equal(grid.actions, features.actions)
        np.testing.assert_array_equal(grid.rewards, features.rewards)
        assert grid.states[:, 3].sum() == grid.length  # Ms. Pac-Man on one tile per state


def test_a_corridor_following_recording_is_exactly_a_junction_env_game(tmp_path):
    """A player who decides only at decision points (random moves there) and follows every
    corridor (the junction env's way on) in between: cut into junction steps, the
    recording is the junction env's game from the same seed with the moves taken."""
    rng = np.random.default_rng(5)
    t = tables()
    state = {"at_decision": True}

    def choose(observation, info, env):
        game = env.unwrapped.game
        if "life_lost" in info:
            state["at_decision"] = bool(ends_junction_step(game, np.array([info["life_lost"]]))[0])
        if state["at_decision"]:
            return int(rng.integers(0, 5)), None
        return int(t.options[game.pacman[0], game.pacman_dir[0], 0]), None

    episode = scripted_episode(pb_envs.PACMAN_ID, choose, 21, "test: junction player",
                               {"decision": "tick"})
    path = tmp_path / "junction_player.npz"
    save(path, [episode])
    (cut,) = demos.load(path, decision="junction")
    env = gym.make(pb_envs.PACMAN_ID, decision="junction")
    observation, _ = env.reset(seed=21)
    rewards, states = [], []
    for action in cut.actions.tolist():
        states.append(observation)
        observation, reward, terminated, truncated, _ = env.step(action)
        rewards.append(reward)
    assert terminated or truncated
    np.testing.assert_array_equal(cut.rewards, rewards)
    np.testing.assert_array_equal(cut.states, states)
    assert cut.total_return == episode.score
    assert NEUTRAL in cut.actions or cut.length > 50


def test_the_classic_envs_record_and_replay(tmp_path):
    rng = np.random.default_rng(0)
    episodes = [
        corridor_episode(8),
        scripted_episode("MountainCar-PB-v0", lambda o, i, e: (2 if o[1] >= 0 else 0, None),
                         3, "test: energy pumping"),
        scripted_episode("Acrobot-PB-v0", lambda o, i, e: (int(rng.integers(3)), 1 / 3), 4,
                         "test: random torque", {"dynamics": "book"}),
    ]
    path = tmp_path / "classic.npz"
    save(path, episodes)
    trajectories = demos.load(path)
    for trajectory, episode in zip(trajectories, episodes, strict=True):
        assert trajectory.scoring is STEPS_TO_GOAL
        assert trajectory.horizon == gym.spec(episode.env_id).max_episode_steps
        assert trajectory.headline == episode.score
        np.testing.assert_array_equal(trajectory.actions, episode.actions)
        # Regenerated observations: the env's, step by step.
        env = gym.make(episode.env_id, **episode.env_kwargs)
        observation, _ = env.reset(seed=episode.seed)
        for state, action in zip(trajectory.states, episode.actions.tolist(), strict=True):
            np.testing.assert_array_equal(state, observation)
            observation, *_ = env.step(action)
    mountain_car = trajectories[1]
    assert mountain_car.goal_reached and mountain_car.length < 200
    assert trajectories[2].truncated and trajectories[2].length == 2000
    np.testing.assert_array_equal(trajectories[2].behaviour_probs, np.full(2000, 1 / 3))
    assert read(path)[2].env_kwargs == {"fixed_start": False, "dynamics": "book"}
    with pytest.raises(ValueError, match="invalid obs_type 'grid': CorridorWorld-PB-v0 has one"):
        demos.load(path, obs_type="grid")
    with pytest.raises(ValueError, match="invalid decision 'junction': CorridorWorld-PB-v0"):
        demos.load(path, decision="junction")


def test_bad_load_arguments_are_clear_errors():
    with pytest.raises(ValueError, match="invalid obs_type 'pixels': expected one of"):
        demos.load(demos.SHIPPED_DEMOS, obs_type="pixels", episodes=[0])
    with pytest.raises(ValueError, match="invalid decision 'corner'"):
        demos.load(demos.SHIPPED_DEMOS, decision="corner", episodes=[0])
    with pytest.raises(ValueError, match=r"invalid episodes \[10\]: expected .* in 0\.\.9"):
        demos.load(demos.SHIPPED_DEMOS, episodes=[10])


@pytest.mark.slow
def test_loaded_demos_are_policyboost_demonstrations(tmp_path, features_junctions):
    """``demos`` never imports ``agents``; what it returns is what PolicyBoost takes."""
    from agents.policyboost import PolicyBoost

    path = tmp_path / "corridor.npz"
    save(path, [corridor_episode(seed) for seed in range(3)])
    corridor = demos.load(path)
    learner = PolicyBoost(n_trajectories=4, demonstrations=corridor)
    assert learner.demonstrations == corridor
    history = learner.learn("CorridorWorld-PB-v0", iterations=1, seed=0)
    assert len(history) == 1 and learner.potential.n_trees == 1
    assert PolicyBoost(demonstrations=features_junctions).demonstrations == features_junctions
