"""The stored optimum of the classic domains (pb_envs/reference.json) and its loader."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

import pb_envs
from pb_envs.reference import REFERENCE_PATH, optimal_steps

EXPECTED_MEANS = {
    "CorridorWorld-PB-v0": (20.0, 27.0),
    "MountainCar-PB-v0": (70.0, 100.0),
    "Acrobot-PB-v0": (40.0, 65.0),
}


def load_benchmark():
    path = Path(__file__).parents[1] / "benchmarks" / "optimal_steps.py"
    spec = importlib.util.spec_from_file_location("optimal_steps", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("env_id", pb_envs.CLASSIC_ENV_IDS)
def test_loader_returns_the_stored_numbers(env_id):
    stored = json.loads(REFERENCE_PATH.read_text())[env_id]
    reference = optimal_steps(env_id)
    assert reference == stored
    values = np.array(reference["per_start"])
    assert reference["seed"] == 0 and reference["num_starts"] == len(values) == 200
    assert reference["mean"] == pytest.approx(values.mean())
    assert reference["median"] == pytest.approx(np.median(values))
    assert (reference["min"], reference["max"]) == (values.min(), values.max())
    low, high = EXPECTED_MEANS[env_id]
    assert low < reference["mean"] < high
    assert values.min() >= 1 and values.max() <= pb_envs.CLASSIC_ENVS[env_id][2]
    reference["per_start"].clear()
    assert len(optimal_steps(env_id)["per_start"]) == 200  # a copy, not the cache


def test_unknown_env_id_is_a_clear_error():
    with pytest.raises(ValueError, match=r"unknown env id 'Pong-v5': expected one of .*Acrobot"):
        optimal_steps("Pong-v5")


@pytest.mark.slow
def test_corridor_dynamic_programming_reproduces_the_stored_values():
    benchmark = load_benchmark()
    reference = optimal_steps("CorridorWorld-PB-v0")
    starts = benchmark.env_starts("CorridorWorld-PB-v0")
    recomputed = benchmark.corridor_reference(starts, reference["grid_resolution"][0])
    np.testing.assert_allclose(recomputed["per_start"], reference["per_start"], rtol=1e-9)
    assert np.mean(recomputed["per_start"]) == pytest.approx(reference["mean"], rel=1e-9)


def test_corridor_optimum_is_below_the_nearer_exit_heuristic():
    """The DP's expected steps are a lower bound for any policy, here the nearer-exit one."""
    import gymnasium as gym

    vector = gym.make_vec("CorridorWorld-PB-v0", num_envs=2000)
    observations, _ = vector.reset(seed=1)
    steps = np.zeros(2000)
    done = np.zeros(2000, dtype=bool)
    for step in range(1, 201):
        observations, _, terminated, _, _ = vector.step((observations[:, 0] > 5).astype(int))
        steps[terminated & ~done] = step
        done |= terminated
    assert done.all()
    # Same start distribution, so the means compare within sampling error (sd ≈ 7 steps).
    assert optimal_steps("CorridorWorld-PB-v0")["mean"] < steps.mean() + 3 * 7 / np.sqrt(2000)
