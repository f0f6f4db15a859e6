"""Synthetic leaderboard result files in the runner's schema (format version 1), so the
report's tests do not depend on the runner.

:func:`write_fixture` writes every figure's cells with known final scores (the greedy
mean at the last evaluation is exactly the given value; earlier evaluations differ) and
seeded curves that move from a start value towards the final one. The numbers are chosen
so that every claim C1-C7 holds; tests change or drop cells to get the other verdicts.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pb_bench.results import config_hash
from pb_core.files import write_json_atomically

CORRIDOR, MOUNTAIN_CAR, ACROBOT = "CorridorWorld-PB-v0", "MountainCar-PB-v0", "Acrobot-PB-v0"
HELICOPTER, PACMAN = "HelicopterHover-PB-v0", "PacMan-PB-v0"
METRICS = {
    CORRIDOR: ("steps_to_goal", False),
    MOUNTAIN_CAR: ("steps_to_goal", False),
    ACROBOT: ("steps_to_goal", False),
    HELICOPTER: ("hovering_steps", True),
    PACMAN: ("game_score", True),
}
OPTIMUM = {CORRIDOR: 23.2, MOUNTAIN_CAR: 86.1, ACROBOT: 53.7}
START = {CORRIDOR: 60.0, MOUNTAIN_CAR: 1500.0, ACROBOT: 900.0, HELICOPTER: 8.0, PACMAN: 300.0}
LEARNERS = {
    "policyboost": ("PolicyBoost (default)", "default"),
    "nppg": ("NPPG (tuned)", "tuned"),
    "reinforce": ("REINFORCE", None),
    "sarsa": ("Sarsa(λ)", None),
    "lspi": ("LSPI", None),
}


def config(
    figure: str,
    env_id: str,
    kind: str,
    label: str,
    seed: int,
    *,
    learner: str | None = None,
    config_name: str | None = None,
    controller: str | None = None,
    variant: dict[str, Any] | None = None,
    protocol: str = "paper",
    iterations: int = 20,
    every: int = 5,
    demonstrations: str | None = None,
) -> dict[str, Any]:
    """A cell's config in the runner's schema."""
    return {
        "figure": figure,
        "env_id": env_id,
        "env_kwargs": {},
        "kind": kind,
        "learner": learner,
        "config": config_name,
        "params": dict(variant or {}),
        "controller": controller,
        "label": label,
        "variant": dict(variant or {}),
        "protocol": protocol,
        "seed": seed,
        "iterations": iterations if kind == "learner" else 0,
        "n_trajectories": 50,
        "evaluation": {"every": every, "episodes": 3, "seed": 1_000_000},
        "demonstrations": demonstrations,
    }


def _episodes(mean: float, spread: float) -> list[float]:
    return [mean - spread, mean, mean + spread]


def document(
    cell_config: dict[str, Any],
    final: float,
    start: float | None = None,
    expected_reward: Sequence[float] | None = None,
    wall_time: float = 10.0,
    policy_file: str | None = None,
) -> dict[str, Any]:
    """A result document whose last greedy evaluation mean is exactly ``final``.

    A learner's training curve and evaluations move geometrically from ``start`` to
    ``final`` with a little seeded noise, 5% of its greedy decisions ties; a reference row
    has one evaluation only."""
    env_id, seed = cell_config["env_id"], cell_config["seed"]
    metric, higher = METRICS[env_id]
    rng = np.random.default_rng([seed, len(cell_config["label"]), int(final)])
    iterations = cell_config["iterations"]
    history, evaluations = [], []
    if cell_config["kind"] == "learner":
        start = START[env_id] if start is None else start
        env_steps = 0
        for t in range(1, iterations + 1):
            level = start * (final / start) ** (t / iterations)
            value = level * float(np.exp(rng.normal(0.0, 0.05)))
            env_steps += int(50 * value) if metric != "game_score" else 50 * 400
            history.append({
                "iteration": t, "env_steps": env_steps, "metric": metric,
                "mean_metric": value, "std_metric": 0.2 * value, "mean_steps": value,
                "std_steps": 0.2 * value, "mean_return": -value, "std_return": 0.2 * value,
                "mean_trajectory_reward": -value / 2000, "goal_rate": 1.0,
                "wall_time": 0.1 * t, "time_sampling": 0.05, "time_labels": 0.01,
                "time_fit": 0.04,
            })
        every = cell_config["evaluation"]["every"]
        points = [*range(every, iterations, every), iterations]
        for t in points:
            level = final if t == iterations else start * (final / start) ** (t / iterations) * 1.1
            evaluations.append({
                "iteration": t,
                "greedy": {"mean": level, "per_episode": _episodes(level, 1.0),
                           "tie_fraction": 0.05},
                "stochastic": {"mean": level * 1.05, "per_episode": _episodes(level * 1.05, 1.0)},
            })
    else:
        env_steps = int(3 * final)
        stochastic = None
        if cell_config["kind"] == "controller":
            stochastic = {"mean": final, "per_episode": _episodes(final, 0.0)}
        evaluations.append({
            "iteration": 0,
            "greedy": {"mean": final, "per_episode": _episodes(final, 0.0)},
            "stochastic": stochastic,
        })
    result = {
        "format_version": 1,
        "hash": config_hash(cell_config),
        "config": cell_config,
        "package_version": "0.1.0",
        "git_commit": "0123456789abcdef0123456789abcdef01234567",
        "metric": metric,
        "higher_is_better": higher,
        "history": history,
        "evaluations": evaluations,
        "expected_reward": None if expected_reward is None else [float(v) for v in expected_reward],
        "env_steps": env_steps if cell_config["kind"] != "learner" else history[-1]["env_steps"],
        "wall_time": wall_time,
    }
    if policy_file is not None:
        result["policy_file"] = policy_file
    return result


def write(results: Path, result: dict[str, Any]) -> Path:
    """Write ``result`` where the runner would: ``<results>/<figure>/<hash>.json``."""
    path = results / result["config"]["figure"] / f"{result['hash']}.json"
    write_json_atomically(path, result)
    return path


def _learner_cells(figure: str, env_id: str, learner: str, finals: Iterable[float],
                   **options: Any) -> list[dict[str, Any]]:
    label, config_name = LEARNERS[learner]
    label = options.pop("label", label)
    config_name = options.pop("config_name", config_name)
    start = options.pop("start", None)
    expected = options.pop("expected_reward", None)
    wall_time = options.pop("wall_time", 10.0)
    return [
        document(
            config(figure, env_id, "learner", label, seed, learner=learner,
                   config_name=config_name, **options),
            final, start,
            None if expected is None else expected(seed), wall_time=wall_time + seed,
        )
        for seed, final in enumerate(finals)
    ]


def _references(figure: str, env_id: str, controllers: dict[str, float]) -> list[dict[str, Any]]:
    cells = [
        document(config(figure, env_id, "controller", name, seed, controller=name), value + seed)
        for name, value in controllers.items()
        for seed in range(2)
    ]
    if env_id in OPTIMUM:
        cells.append(document(config(figure, env_id, "optimum", "optimum", 0), OPTIMUM[env_id]))
    return cells


FIG4_FINALS = {
    CORRIDOR: {"policyboost": [24.0, 25.0, 26.0], "nppg": [24.0, 26.0, 25.0],
               "reinforce": [25.0, 27.0, 26.0], "sarsa": [30.0, 31.0, 35.0],
               "lspi": [40.0, 45.0, 50.0]},
    MOUNTAIN_CAR: {"policyboost": [95.0, 100.0, 105.0], "nppg": [400.0, 500.0, 600.0],
                   "reinforce": [1500.0, 1800.0, 2000.0], "sarsa": [140.0, 150.0, 160.0],
                   "lspi": [300.0, 320.0, 340.0]},
    ACROBOT: {"policyboost": [60.0, 62.0, 64.0], "nppg": [300.0, 350.0, 400.0],
              "reinforce": [200.0, 250.0, 300.0], "sarsa": [100.0, 110.0, 120.0],
              "lspi": [150.0, 160.0, 170.0]},
}
"""Figure 4's final greedy steps per seed: PolicyBoost within 1.2x of the optimum,
tied with the baselines on Corridor World, clearly ahead on the others."""

LEARNING_RATES = (0.01, 0.05, 0.1, 0.5, 1.0, 5.0, 10.0)
DEPTHS = (10, 50, 100, 150, 200)
POOLS = ((0, 0), (1, 10), (10, 1), (10, 10), (10, 100))


def _grid_finals(bad: bool, k: int) -> list[float]:
    base = 400.0 if bad else 100.0 + 3.0 * k
    return [base - 5.0, base, base + 5.0]


def fixture_cells(seeds: int = 3, iterations: int = 20) -> list[dict[str, Any]]:
    """Every figure's result documents (``seeds`` seeds per learner row, from the
    fixed finals of 3 seeds extended with small offsets)."""

    def finals(values: Sequence[float]) -> list[float]:
        return [values[s % len(values)] * (1 + 0.01 * (s // len(values))) for s in range(seeds)]

    cells: list[dict[str, Any]] = []
    for env_id in (CORRIDOR, MOUNTAIN_CAR, ACROBOT):
        for learner, values in FIG4_FINALS[env_id].items():
            cells += _learner_cells("fig4", env_id, learner, finals(values), iterations=iterations)
        cells += _references("fig4", env_id, {"random": START[env_id] * 1.3})
    cells += _learner_cells("fig4", MOUNTAIN_CAR, "policyboost", finals([130.0, 140.0, 150.0]),
                            iterations=iterations, protocol="authors")
    grids = (
        ("fig1", [{"step_size": v} for v in LEARNING_RATES], {5.0, 10.0}),
        ("fig2", [{"tree_depth": v} for v in DEPTHS], {10}),
        ("fig3", [{"pool_best": b, "pool_uniform": u} for b, u in POOLS], {(0, 0)}),
    )
    for figure, variants, bad in grids:
        for env_id in (MOUNTAIN_CAR, ACROBOT):
            for k, variant in enumerate(variants):
                values = tuple(variant.values())
                is_bad = (values if len(values) > 1 else values[0]) in bad
                cells += _learner_cells(figure, env_id, "policyboost",
                                        finals(_grid_finals(is_bad, k)),
                                        variant=variant, iterations=iterations)
    ramp = np.linspace(0.0, 1.0, iterations)
    cells += _learner_cells(
        "fig5", MOUNTAIN_CAR, "policyboost", finals([95.0, 100.0, 105.0]), iterations=iterations,
        expected_reward=lambda seed: -0.6 + 1.1 * ramp + 0.02 * seed,
    )
    cells += _learner_cells(
        "fig5", MOUNTAIN_CAR, "nppg", finals([400.0, 500.0, 600.0]), iterations=iterations,
        expected_reward=lambda seed: -0.6 + 0.05 * np.sin(3 * ramp + seed),
    )
    cells += _learner_cells("fig6", HELICOPTER, "policyboost", finals([250.0, 300.0, 350.0]),
                            iterations=iterations)
    cells += _learner_cells("fig6", HELICOPTER, "nppg", finals([8.0, 8.0, 8.0]),
                            start=8.0, iterations=iterations)
    cells += _learner_cells("fig6", HELICOPTER, "sarsa", finals([20.0, 30.0, 25.0]),
                            iterations=iterations)
    cells += _learner_cells("fig6", HELICOPTER, "reinforce", finals([9.0, 12.0, 10.0]),
                            iterations=iterations)
    cells += _references("fig6", HELICOPTER, {"hover": 5990.0})
    cells += _learner_cells("fig7", PACMAN, "policyboost", finals([2400.0, 2500.0, 2600.0]),
                            iterations=iterations)
    cells += _learner_cells("fig7", PACMAN, "policyboost", finals([4900.0, 5000.0, 5100.0]),
                            iterations=iterations, label="PolicyBoost_demo",
                            demonstrations="shipped", start=3000.0)
    cells += _learner_cells("fig7", PACMAN, "nppg", finals([1400.0, 1500.0, 1600.0]),
                            iterations=iterations)
    cells += _references("fig7", PACMAN, {"random": 250.0, "starter": 4000.0})
    return cells


def write_fixture(results: Path, seeds: int = 3, iterations: int = 20) -> list[Path]:
    """Write :func:`fixture_cells` under ``results``; the paths written, sorted."""
    return sorted(write(results, cell) for cell in fixture_cells(seeds, iterations))
