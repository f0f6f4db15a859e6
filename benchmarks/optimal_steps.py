"""The best achievable steps-to-goal of the three classic domains, over 200 seeded starts.

The starts are the env's own: ``gym.make_vec(id, num_envs=200).reset(seed=0)``.

- Corridor World: the noise makes the optimum an expectation. Policy iteration on a
  grid over [0, 10] (the Gaussian step integrated over each grid cell, exits cost
  nothing more) gives the expected number of steps to exit under the optimal policy;
  each start's value is interpolated linearly. The 200-step horizon is ignored: the
  optimal policy exits within it with probability 1 - 1e-12 or so.
- Mountain Car and Acrobot (deterministic): breadth-first search over the 3 actions,
  all starts in one batch, with the states of each depth deduplicated on a grid (the
  first state to reach a cell stands for it; later depths never revisit a cell). The
  search moves real states with the envs' ``BatchedDynamics.transition``, so the path it
  finds is a real action sequence; each is replayed through ``gym.make(id).unwrapped``
  and the replayed count is what is reported. The figures are therefore achievable
  upper bounds on the optimum; a finer grid can only lower them (towards the optimum).
  The Acrobot grid is coarser than Mountain Car's (4 dimensions): see ``ACROBOT_GRID``.

    python benchmarks/optimal_steps.py            # compute and print
    python benchmarks/optimal_steps.py --write    # also store pb_envs/reference.json
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from math import erf, sqrt
from pathlib import Path

import gymnasium as gym
import numpy as np

import pb_envs
from pb_envs import acrobot, mountain_car
from pb_envs.acrobot import AcrobotDynamics
from pb_envs.corridor_world import CORRIDOR_LENGTH, NOISE_SCALE, STEP_SIZE
from pb_envs.mountain_car import MountainCarDynamics

SEED = 0
NUM_STARTS = 200
CORRIDOR_GRID = 0.005
# Mountain Car: on the first 20 starts, grids of (0.002, 0.0002), (0.001, 0.0001) and
# (0.0005, 0.00005) find the same step counts, in 7 s, 35 s and 170 s.
MOUNTAIN_CAR_GRID = (0.002, 0.0002)
# Acrobot, on the first 10 starts: cells of (0.2 rad, 0.8 rad/s) give a mean of 81.1 steps
# in 0.3 s, (0.1, 0.5) 56.7 in 1.4 s, (0.07, 0.35) 51.8 in 6 s, (0.05, 0.25) 51.5 in 31 s.
# The third: the finer grid would cost ten minutes for 200 starts, for 0.3 steps.
ACROBOT_GRID = (0.07, 0.07, 0.35, 0.35)
REFERENCE_PATH = Path(pb_envs.__file__).with_name("reference.json")


def env_starts(env_id: str, num_starts: int = NUM_STARTS, seed: int = SEED) -> np.ndarray:
    """The start states the env itself draws for ``num_starts`` rows and ``seed``."""
    vector = gym.make_vec(env_id, num_envs=num_starts)
    starts, _ = vector.reset(seed=seed)
    vector.close()
    return starts


def _normal_cdf(z: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.vectorize(erf)(z / sqrt(2.0)))


def corridor_expected_steps(resolution: float = CORRIDOR_GRID) -> tuple[np.ndarray, np.ndarray]:
    """Expected steps to exit under the optimal policy at every grid point, by policy iteration.

    Returns ``(grid, values)``. A point stands for the cell of width ``resolution``
    around it (cut at the exits); the probability of a step landing in a cell is the
    Gaussian mass of the cell, and the mass beyond 0 or 10 ends the episode.
    """
    grid = np.linspace(0.0, CORRIDOR_LENGTH, round(CORRIDOR_LENGTH / resolution) + 1)
    edges = np.concatenate(([0.0], (grid[:-1] + grid[1:]) / 2, [CORRIDOR_LENGTH]))
    transitions = []
    for direction in (-1.0, 1.0):
        mean = grid[:, None] + STEP_SIZE * direction
        cdf = _normal_cdf((edges[None, :] - mean) / NOISE_SCALE)
        transitions.append(np.diff(cdf, axis=1))
    policy = (grid > CORRIDOR_LENGTH / 2).astype(np.int64)  # the nearer exit, to begin with
    identity = np.eye(len(grid))
    while True:
        chosen = np.where(policy[:, None] == 1, transitions[1], transitions[0])
        values = np.linalg.solve(identity - chosen, np.ones(len(grid)))
        q = np.stack([1.0 + t @ values for t in transitions], axis=1)
        # Keep the current action on ties, so that the iteration stops.
        better = q[np.arange(len(grid)), 1 - policy] < q[np.arange(len(grid)), policy] - 1e-12
        if not better.any():
            return grid, values
        policy = np.where(better, 1 - policy, policy)


def corridor_reference(starts: np.ndarray, resolution: float = CORRIDOR_GRID) -> dict:
    grid, values = corridor_expected_steps(resolution)
    return {
        "method": "policy iteration on a grid over [0, 10], Gaussian step mass per cell; "
        "expected steps to exit, interpolated at each start",
        "grid_resolution": [resolution],
        "per_start": np.interp(starts[:, 0], grid, values).tolist(),
    }


def grid_search(dynamics, starts: np.ndarray, resolution: tuple[float, ...], max_depth: int):
    """Breadth-first search of every start at once; returns one action sequence per start.

    Each depth keeps, per start and grid cell, the first new state in it. Raises if a
    start has no path within ``max_depth`` steps.
    """
    low = dynamics.observation_space.low
    high = dynamics.observation_space.high
    resolution = np.asarray(resolution)
    cells = np.floor((high - low) / resolution).astype(np.int64) + 1
    radix = np.concatenate((np.cumprod(cells[::-1])[::-1][1:], [1]))
    cells_per_start = int(np.prod(cells))

    def keys(states: np.ndarray, owners: np.ndarray) -> np.ndarray:
        index = np.floor((states - low) / resolution).astype(np.int64)
        return owners * cells_per_start + index @ radix

    num_actions = dynamics.action_space.n
    owners = np.arange(len(starts))
    states = starts.copy()
    visited = np.sort(keys(states, owners))
    layers = []  # per depth: (parent row in the previous depth, action)
    paths: dict[int, list[int]] = {}
    rng = np.random.default_rng(0)  # the signature's generator; these dynamics draw nothing
    for _ in range(max_depth):
        parents = np.repeat(np.arange(len(states)), num_actions)
        actions = np.tile(np.arange(num_actions), len(states))
        next_states, _, terminated = dynamics.transition(states[parents], actions, rng)
        next_owners = owners[parents]
        layers.append((parents, actions))
        for row in np.flatnonzero(terminated):
            owner = int(next_owners[row])
            if owner not in paths:
                paths[owner] = _backtrack(layers, row)
        if len(paths) == len(starts):
            return [paths[i] for i in range(len(starts))]
        keep = ~terminated & ~np.isin(next_owners, list(paths))
        candidate_keys = keys(next_states, next_owners)
        unique_keys, first = np.unique(np.where(keep, candidate_keys, -1), return_index=True)
        first = first[unique_keys >= 0]
        unique_keys = unique_keys[unique_keys >= 0]
        position = np.searchsorted(visited, unique_keys)
        seen = (position < len(visited)) & (
            visited[np.minimum(position, len(visited) - 1)] == unique_keys
        )
        first = np.sort(first[~seen])
        visited = np.sort(np.concatenate((visited, unique_keys[~seen])))
        # The search continues from the new rows only; the layer is re-indexed to them.
        layers[-1] = (parents[first], actions[first])
        states, owners = next_states[first], next_owners[first]
    missing = sorted(set(range(len(starts))) - set(paths))
    raise RuntimeError(f"no path within {max_depth} steps for starts {missing}")


def _backtrack(layers, row: int) -> list[int]:
    """The actions that lead to ``row`` of the last layer (its parents layer by layer)."""
    actions = []
    parents, chosen = layers[-1]
    actions.append(int(chosen[row]))
    row = int(parents[row])
    for parents, chosen in reversed(layers[:-1]):
        actions.append(int(chosen[row]))
        row = int(parents[row])
    return actions[::-1]


def replayed_steps(env_id: str, start: np.ndarray, actions: list[int], **kwargs) -> int:
    """Steps to the goal of ``actions`` from ``start`` in the real env (raises if it misses)."""
    env = gym.make(env_id, **kwargs).unwrapped
    env.reset(seed=0)
    env.state = start.copy()
    for step, action in enumerate(actions, start=1):
        _, _, terminated, _, _ = env.step(action)
        if terminated:
            return step
    raise RuntimeError(f"the path found for start {start} does not reach the goal of {env_id}")


def search_reference(env_id: str, dynamics, starts: np.ndarray, resolution, max_depth) -> dict:
    paths = grid_search(dynamics, starts, resolution, max_depth)
    steps = [replayed_steps(env_id, start, path) for start, path in zip(starts, paths, strict=True)]
    return {
        "method": "breadth-first search over the 3 actions, states deduplicated per grid "
        "cell, paths replayed in the real env (an achievable upper bound on the optimum)",
        "grid_resolution": list(resolution),
        "per_start": steps,
    }


def summarise(env_id: str, reference: dict, seconds: float) -> dict:
    values = np.array(reference["per_start"], dtype=np.float64)
    return {
        "env_id": env_id,
        **reference,
        "seed": SEED,
        "num_starts": len(values),
        "mean": float(values.mean()),
        "median": float(np.median(values)),
        "min": float(values.min()),
        "max": float(values.max()),
        "seconds": seconds,
    }


def compute_all() -> list[dict]:
    jobs = {
        "CorridorWorld-PB-v0": lambda starts: corridor_reference(starts),
        "MountainCar-PB-v0": lambda starts: search_reference(
            "MountainCar-PB-v0", MountainCarDynamics(), starts, MOUNTAIN_CAR_GRID,
            mountain_car.HORIZON,
        ),
        "Acrobot-PB-v0": lambda starts: search_reference(
            "Acrobot-PB-v0", AcrobotDynamics("authors"), starts, ACROBOT_GRID, acrobot.HORIZON
        ),
    }
    results = []
    for env_id, job in jobs.items():
        began = time.perf_counter()
        reference = job(env_starts(env_id))
        results.append(summarise(env_id, reference, time.perf_counter() - began))
    return results


def write_atomically(path: Path, results: list[dict]) -> None:
    stored = {
        r["env_id"]: {key: value for key, value in r.items() if key not in ("env_id", "seconds")}
        for r in results
    }
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(handle, "w") as file:
            json.dump(stored, file, indent=1)
            file.write("\n")
        os.replace(temporary, path)
    except BaseException:
        os.unlink(temporary)
        raise


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--write", action="store_true", help=f"store the results in {REFERENCE_PATH}"
    )
    args = parser.parse_args()
    results = compute_all()
    print(f"optimal steps to goal over {NUM_STARTS} starts (seed {SEED})")
    print(
        f"{'env':<22} {'mean':>8} {'median':>8} {'min':>7} {'max':>7} {'grid':>26} "
        f"{'seconds':>8}"
    )
    for r in results:
        grid = "x".join(f"{g:g}" for g in r["grid_resolution"])
        print(
            f"{r['env_id']:<22} {r['mean']:8.2f} {r['median']:8.2f} {r['min']:7.2f} "
            f"{r['max']:7.2f} {grid:>26} {r['seconds']:8.1f}"
        )
    if args.write:
        write_atomically(REFERENCE_PATH, results)
        print(f"wrote {REFERENCE_PATH}")


if __name__ == "__main__":
    main()
