"""The optimum's greedy action on the state planes of ``policies.png``, the row the
learners' maps are drawn next to.

- Corridor World: walk to the nearer exit (:class:`agents.reference.CorridorNearerExitPolicy`,
  the policy that policy iteration finds for the spec's noise: ``benchmarks/optimal_steps.py``).
- Mountain Car: value iteration of the steps to the goal on a grid over the state plane.
  Every cell's centre is moved one step by each action with the env's own transition
  (:func:`pb_envs.mountain_car.mountain_car_transition`), and lands in the cell nearest
  to where it arrives; V = 0 at the goal and V(s) = 1 + min_a V(s'_a) elsewhere, swept
  until nothing changes. A state's optimal actions are the minimisers of V(s'_a) over its
  cell's moves. Counted in whole steps, about half of the plane is indifferent between
  all three actions and a fifth between two, so the map marks states where several
  actions are optimal (:data:`SEVERAL`); the policy that is flown takes the first
  minimiser (left, then none, then right). The grid is an approximation of
  the continuous optimum: :func:`mountain_car_policy_steps` flies the policy on the real
  dynamics, so the map can be judged by its steps against the stored optimum
  (:func:`pb_envs.reference.optimal_steps`).
"""

from __future__ import annotations

from functools import cache

import gymnasium as gym
import numpy as np

from agents.reference import CorridorNearerExitPolicy
from pb_envs.mountain_car import (
    GOAL_POSITION,
    MAX_POSITION,
    MAX_SPEED,
    MIN_POSITION,
    mountain_car_transition,
)
from pb_envs.reference import optimal_steps

MOUNTAIN_CAR_CELLS = (901, 701)
"""Grid points per dimension (position, velocity): spacing 0.002 and 0.0002, the finest
grid of the breadth-first search of ``benchmarks/optimal_steps.py``."""
SEVERAL = -1
"""The map's code for a state where more than one action is optimal."""
HORIZON = 2000
"""A cell whose value exceeds the horizon never reaches the goal within an episode."""


class MountainCarValueIteration:
    """V and the one-step moves of every grid cell (module docstring)."""

    def __init__(self, cells: tuple[int, int] = MOUNTAIN_CAR_CELLS):
        self.positions = np.linspace(MIN_POSITION, MAX_POSITION, cells[0])
        self.velocities = np.linspace(-MAX_SPEED, MAX_SPEED, cells[1])
        grid = np.stack(np.meshgrid(self.positions, self.velocities, indexing="ij"), -1)
        states = grid.reshape(-1, 2)
        self.goal = states[:, 0] >= GOAL_POSITION
        self.moves = np.stack(
            [self.cell_of(mountain_car_transition(states, np.full(len(states), a), None)[0])
             for a in range(3)], axis=1,
        )
        self.values = self._iterate()

    def cell_of(self, states: np.ndarray) -> np.ndarray:
        """The flat index of the grid cell nearest to each state."""
        step = (self.positions[1] - self.positions[0], self.velocities[1] - self.velocities[0])
        i = np.rint((states[:, 0] - MIN_POSITION) / step[0]).astype(np.int64)
        j = np.rint((states[:, 1] + MAX_SPEED) / step[1]).astype(np.int64)
        i = np.clip(i, 0, len(self.positions) - 1)
        j = np.clip(j, 0, len(self.velocities) - 1)
        return i * len(self.velocities) + j

    def _iterate(self) -> np.ndarray:
        values = np.where(self.goal, 0.0, np.inf)
        for _ in range(HORIZON):
            updated = np.where(self.goal, 0.0, 1.0 + values[self.moves].min(axis=1))
            if np.array_equal(updated, values):
                break
            values = updated
        return values

    def optimal(self, states: np.ndarray) -> np.ndarray:
        """``(n, 3)`` bool: which actions (0 left, 1 none, 2 right) are optimal in each
        state, by its cell."""
        successors = self.values[self.moves[self.cell_of(states)]]
        return successors == successors.min(axis=1, keepdims=True)

    def act(self, states: np.ndarray) -> np.ndarray:
        """The first optimal action of each state."""
        return np.argmax(self.optimal(states), axis=1)


@cache
def mountain_car_value_iteration() -> MountainCarValueIteration:
    """The value iteration on :data:`MOUNTAIN_CAR_CELLS`, computed once per process."""
    return MountainCarValueIteration()


def mountain_car_policy_steps(starts: np.ndarray, policy: MountainCarValueIteration) -> np.ndarray:
    """Steps to the goal of the grid policy flown on the real dynamics from each start
    (the horizon, 2000, where it does not arrive)."""
    states = np.array(starts, dtype=np.float64)
    steps = np.zeros(len(states), dtype=np.int64)
    running = np.ones(len(states), dtype=np.bool_)
    for _ in range(HORIZON):
        if not running.any():
            break
        states, _, terminated = mountain_car_transition(states, policy.act(states), ~running)
        steps += running
        running &= ~terminated
    return steps


def reference_starts(env_id: str) -> np.ndarray:
    """The start states of the stored optimum (:func:`pb_envs.reference.optimal_steps`):
    the env's own vector reset of ``num_starts`` rows with its ``seed``."""
    optimum = optimal_steps(env_id)
    vector = gym.make_vec(env_id, num_envs=optimum["num_starts"])
    try:
        return vector.reset(seed=optimum["seed"])[0]
    finally:
        vector.close()


def optimal_actions(env_id: str, states: np.ndarray) -> np.ndarray:
    """The optimum's action of ``env_id`` on a batch of states, :data:`SEVERAL` where more
    than one is optimal (module docstring)."""
    states = np.asarray(states, dtype=np.float64)
    if env_id == "CorridorWorld-PB-v0":
        env = gym.make(env_id)
        try:
            return CorridorNearerExitPolicy(env).act(states)
        finally:
            env.close()
    if env_id == "MountainCar-PB-v0":
        optimal = mountain_car_value_iteration().optimal(states)
        return np.where(optimal.sum(axis=1) > 1, SEVERAL, np.argmax(optimal, axis=1))
    raise ValueError(
        f"unknown env id {env_id!r} for an optimal action map: expected CorridorWorld-PB-v0 "
        "or MountainCar-PB-v0"
    )
