"""The hand-written reference controllers reach the goal; mismatched envs are clear errors."""

import gymnasium as gym
import numpy as np
import pytest

import pb_envs
from agents.reference import (
    POLICY_ENVS,
    REFERENCE_POLICIES,
    CorridorNearerExitPolicy,
    MountainCarVelocityPolicy,
    check_policy_fits,
)
from pb_bench.cli import main
from pb_bench.rollout import run_episodes
from pb_envs.reference import optimal_steps


def test_every_reference_policy_names_its_envs():
    assert set(POLICY_ENVS) == set(REFERENCE_POLICIES)
    for envs in POLICY_ENVS.values():
        assert envs is None or all(env_id in pb_envs.ENV_IDS for env_id in envs)


def test_nearer_exit_walks_to_the_nearer_end():
    policy = CorridorNearerExitPolicy(gym.spaces.Discrete(2))
    actions = policy.act(np.array([[0.5], [4.99], [5.0], [9.5]]))
    assert actions.tolist() == [0, 0, 1, 1]


def test_nearer_exit_is_near_the_computed_optimum_on_corridor():
    env = gym.make_vec("CorridorWorld-PB-v0", num_envs=50)
    policy = CorridorNearerExitPolicy(env.single_action_space)
    stats = run_episodes(env, policy.act, 500, seed=3)
    optimum = optimal_steps("CorridorWorld-PB-v0")["mean"]
    # Walking to the nearer exit is the optimal behaviour (spec); the DP optimum is
    # 23.2 steps over its starts: 500 episodes of sd ≈ 5 put the mean within ±1.
    assert (stats.lengths < 200).all()
    assert abs(stats.lengths.mean() - optimum) < 1.5


def test_velocity_sign_pushes_with_the_velocity():
    policy = MountainCarVelocityPolicy(gym.spaces.Discrete(3))
    actions = policy.act(np.array([[-0.5, 0.01], [-0.5, -0.01], [-0.5, 0.0]]))
    assert actions.tolist() == [2, 0, 2]


def test_velocity_sign_reaches_the_goal_every_episode_on_mountain_car():
    env = gym.make_vec("MountainCar-PB-v0", num_envs=50)
    policy = MountainCarVelocityPolicy(env.single_action_space)
    stats = run_episodes(env, policy.act, 200, seed=5)
    # Every episode ends at the goal (a return above -horizon - 1 would not tell).
    assert (stats.lengths < 2000).all()
    assert (stats.returns == -(stats.lengths - 1) + 1).all()
    # Well below the horizon, and no better than the computed optimum (86 steps).
    assert optimal_steps("MountainCar-PB-v0")["min"] <= stats.lengths.mean() < 200


@pytest.mark.parametrize(
    ("policy", "env_id"),
    [("nearer-exit", "MountainCar-PB-v0"), ("velocity-sign", "Acrobot-PB-v0")],
)
def test_a_controller_for_another_env_is_a_clear_error(policy, env_id, capsys):
    with pytest.raises(ValueError, match=f"'{policy}' does not fit '{env_id}'"):
        check_policy_fits(policy, env_id)
    with pytest.raises(SystemExit) as exit_info:
        main(["rollout", env_id, "--policy", policy, "--episodes", "2"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert f"'{policy}' does not fit '{env_id}'" in err and "written for" in err


def test_rollout_runs_a_fitting_controller(capsys):
    main(["rollout", "MountainCar-PB-v0", "--policy", "velocity-sign", "--episodes", "4",
          "--num-envs", "2"])
    out = capsys.readouterr().out
    assert "policy velocity-sign" in out


def test_controllers_reject_the_wrong_action_space():
    with pytest.raises(TypeError, match="expected Discrete\\(3\\)"):
        MountainCarVelocityPolicy(gym.spaces.Discrete(2))
    with pytest.raises(TypeError, match="expected a Discrete space"):
        CorridorNearerExitPolicy(gym.spaces.Box(0, 1, (1,)))
