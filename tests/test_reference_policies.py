"""The hand-written reference controllers reach the goal; mismatched envs are clear errors."""

import gymnasium as gym
import numpy as np
import pytest

import pb_envs
from agents.episodes import run_episodes
from agents.reference import (
    CONTROLLER_ENVS,
    CONTROLLERS,
    CorridorNearerExitPolicy,
    MountainCarVelocityPolicy,
)
from pb_bench.commands.cli import main
from pb_bench.running.controllers import make_controller
from pb_envs.reference import optimal_steps


def _episodes(env, controller, n, seed):
    return run_episodes(env, lambda obs, rows: (controller.act(obs), None, None), n, seed=seed)


def test_every_reference_controller_names_its_envs():
    assert set(CONTROLLER_ENVS) == set(CONTROLLERS)
    for envs in CONTROLLER_ENVS.values():
        assert envs is None or all(env_id in pb_envs.ENV_IDS for env_id in envs)


def test_nearer_exit_walks_to_the_nearer_end():
    policy = CorridorNearerExitPolicy(gym.make("CorridorWorld-PB-v0"))
    actions = policy.act(np.array([[0.5], [4.99], [5.0], [9.5]]))
    assert actions.tolist() == [0, 0, 1, 1]


def test_nearer_exit_is_near_the_computed_optimum_on_corridor():
    env = gym.make_vec("CorridorWorld-PB-v0", num_envs=50)
    lengths = np.array([t.length for t in _episodes(env, CorridorNearerExitPolicy(env), 500, 3)])
    optimum = optimal_steps("CorridorWorld-PB-v0")["mean"]
    # Walking to the nearer exit is the optimal behaviour (spec); the DP optimum is
    # 23.2 steps over its starts: 500 episodes of sd ≈ 5 put the mean within ±1.
    assert (lengths < 200).all()
    assert abs(lengths.mean() - optimum) < 1.5


def test_velocity_sign_pushes_with_the_velocity():
    policy = MountainCarVelocityPolicy(gym.make("MountainCar-PB-v0"))
    actions = policy.act(np.array([[-0.5, 0.01], [-0.5, -0.01], [-0.5, 0.0]]))
    assert actions.tolist() == [2, 0, 2]


def test_velocity_sign_reaches_the_goal_every_episode_on_mountain_car():
    env = gym.make_vec("MountainCar-PB-v0", num_envs=50)
    episodes = _episodes(env, MountainCarVelocityPolicy(env), 200, 5)
    lengths = np.array([t.length for t in episodes])
    # Every episode ends at the goal (a return above -horizon - 1 would not tell).
    assert all(t.goal_reached for t in episodes) and (lengths < 2000).all()
    assert all(t.total_return == -(t.length - 1) + 1 for t in episodes)
    # Well below the horizon, and no better than the computed optimum (86 steps).
    assert optimal_steps("MountainCar-PB-v0")["min"] <= lengths.mean() < 200


@pytest.mark.parametrize(
    ("policy", "env_id"),
    [("nearer-exit", "MountainCar-PB-v0"), ("velocity-sign", "Acrobot-PB-v0")],
)
def test_a_controller_for_another_env_is_a_clear_error(policy, env_id, capsys):
    env = gym.make_vec(env_id, num_envs=1)
    with pytest.raises(ValueError, match=f"'{policy}' does not fit '{env_id}'"):
        make_controller(policy, env_id, env, seed=0)
    with pytest.raises(SystemExit) as exit_info:
        main(["rollout", env_id, "--policy", policy, "--episodes", "2"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert f"'{policy}' does not fit '{env_id}'" in err and "written for" in err


def test_rollout_runs_a_fitting_controller(capsys):
    main(["rollout", "MountainCar-PB-v0", "--policy", "velocity-sign", "--episodes", "4",
          "--num-envs", "2"])
    out = capsys.readouterr().out
    assert "policy velocity-sign" in out and "goal reached 100%" in out


def test_controllers_reject_the_wrong_action_space():
    with pytest.raises(ValueError, match="expected Discrete\\(3\\)"):
        MountainCarVelocityPolicy(gym.make("CorridorWorld-PB-v0"))
    box_env = gym.vector.SyncVectorEnv([lambda: gym.make("MountainCarContinuous-v0")])
    with pytest.raises(ValueError, match="expected a Discrete space"):
        CorridorNearerExitPolicy(box_env)
