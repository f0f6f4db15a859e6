"""The optimum's action maps of policies.png (pb_bench.reporting.optimal_policy)."""

import numpy as np
import pytest

import pb_envs  # noqa: F401  (registers the envs)
from pb_bench.reporting import optimal_policy
from pb_envs.mountain_car import GOAL_POSITION, mountain_car_transition
from pb_envs.reference import optimal_steps


@pytest.fixture(scope="module")
def grid():
    return optimal_policy.mountain_car_value_iteration()


@pytest.mark.slow
def test_the_grid_policy_flown_on_the_real_dynamics_is_near_the_stored_optimum(grid):
    starts = optimal_policy.reference_starts("MountainCar-PB-v0")
    steps = optimal_policy.mountain_car_policy_steps(starts, grid)
    optimum = optimal_steps("MountainCar-PB-v0")
    assert len(steps) == optimum["num_starts"] == 200
    assert steps.max() < 200  # every start reaches the goal, well inside the horizon
    # the breadth-first search's figures are achievable, so no policy beats them on average
    assert optimum["mean"] <= steps.mean() <= 1.1 * optimum["mean"]


@pytest.mark.slow
def test_values_count_the_steps_to_the_goal(grid):
    goal = np.array([[GOAL_POSITION + 0.01, 0.0]])
    assert grid.values[grid.cell_of(goal)][0] == 0.0
    # one step from the goal: position 0.49 at full speed right arrives with any action
    near = np.array([[0.49, 0.06]])
    arrived = mountain_car_transition(np.repeat(near, 3, 0), np.arange(3), None)[2]
    assert arrived.all()
    assert grid.values[grid.cell_of(near)][0] == 1.0
    assert np.isfinite(grid.values).all()  # the goal is reachable from every cell
    assert grid.values.max() < 200


@pytest.mark.slow
def test_the_map_marks_ties_and_names_the_unique_optimum(grid):
    states = np.array([[-0.5, 0.0], [0.49, 0.06]])
    optimal = grid.optimal(states)
    actions = optimal_policy.optimal_actions("MountainCar-PB-v0", states)
    # at rest in the valley, pushing right first is strictly best (on this grid)
    assert optimal[0].tolist() == [False, False, True] and actions[0] == 2
    # one step from the goal every action arrives: several are optimal
    assert optimal[1].all() and actions[1] == optimal_policy.SEVERAL
    assert grid.act(states).tolist() == [2, 0]  # the flown policy: the first optimal action


def test_corridor_world_walks_to_the_nearer_exit():
    positions = np.array([[0.0], [4.99], [5.0], [9.5]])
    assert optimal_policy.optimal_actions("CorridorWorld-PB-v0", positions).tolist() == [
        0, 0, 1, 1
    ]


def test_unknown_env_is_a_clear_error():
    with pytest.raises(ValueError, match=r"unknown env id 'Acrobot-PB-v0' for an optimal action"):
        optimal_policy.optimal_actions("Acrobot-PB-v0", np.zeros((1, 4)))
