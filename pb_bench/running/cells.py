"""Running one cell of the leaderboard (:mod:`pb_bench.running.experiments`) into its result
document (:mod:`pb_bench.results` gives the format).

A **learner** cell builds ``agents.LEARNERS[learner](**params)``, or the user's class of
a ``module:Class`` learner (:func:`pb_bench.running.user_code.learner_class`), with the
cell's demonstrations (:mod:`pb_bench.running.demonstrations`), trains it ``iterations``
iterations with ``seed`` on :func:`pb_bench.running.envs.training_env` under the cell's
protocol, and evaluates it (:mod:`pb_bench.running.evaluation`;
:func:`pb_bench.running.user_code.learner_evaluation`) after every ``evaluation.every``-th
iteration and after the last; a learner whose ``learn`` returns no record per iteration,
or never calls back with the last, fails the cell with one line. Its history is the
learner's per-iteration records; its ``env_steps`` the training steps (evaluation steps
are not counted). A cell of a figure with ``expected_reward`` also records Figure 5's
normalised expected reward per iteration (:mod:`pb_bench.running.expected_reward`); one
with ``save_policies`` returns the final policy (``learner.policy.save``'s JSON text,
:mod:`agents.policy`) for the runner to store beside the result.

A **controller** cell evaluates the reference controller (or the user's ``module:callable``,
:func:`pb_bench.running.user_code.factory_policy`) once, at iteration 0; it has
one way to play, so its stochastic evaluation is its greedy one. The **optimum** cell
holds the stored per-start optimum of the classic domain (:mod:`pb_envs.reference`) as
its greedy evaluation at iteration 0, with no stochastic one.

Everything a cell draws comes from its seed and the evaluation seed, so running a cell
twice gives the same history and evaluations (all but the clock's fields, ``wall_time``
and the ``time_*`` of each record). The function runs in a worker process and returns
plain data; it writes nothing.
"""

from __future__ import annotations

import os
import re
import subprocess
import tempfile
import time
from dataclasses import dataclass
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import Any

from pb_bench.results import FORMAT_VERSION, config_hash
from pb_bench.running.demonstrations import resolve_demonstrations
from pb_bench.running.envs import training_env
from pb_bench.running.evaluation import controller_policy, evaluate, metric_of
from pb_bench.running.expected_reward import normalised_expected_reward
from pb_bench.running.experiments import Cell
from pb_bench.running.user_code import (
    factory_policy,
    import_attribute,
    is_spec,
    learner_class,
    learner_evaluation,
)
from pb_envs.reference import optimal_steps


@dataclass(frozen=True)
class CellResult:
    """A cell's result document and, if its figure keeps them, its final policy's file text."""

    document: dict[str, Any]
    policy: str | None = None


@cache
def package_version() -> str:
    try:
        return metadata.version("policyboost-bench")
    except metadata.PackageNotFoundError:
        return "unknown"


@cache
def git_commit() -> str | None:
    """The commit of the checkout this package runs from, or None (not a git checkout)."""
    root = Path(__file__).resolve().parent.parent
    try:
        top = subprocess.run(["git", "-C", str(root), "rev-parse", "--show-toplevel", "HEAD"],
                             capture_output=True, text=True, timeout=30, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    lines = top.stdout.split()
    if top.returncode != 0 or len(lines) != 2 or Path(lines[0]).resolve() != root:
        return None
    return lines[1] if re.fullmatch(r"[0-9a-f]{40}", lines[1]) else None


def _run_learner(cell: Cell) -> tuple[dict[str, Any], str | None]:
    config = cell.config
    env_id, env_kwargs = config["env_id"], config["env_kwargs"]
    params = dict(config["params"])
    if config["demonstrations"] is not None:
        params["demonstrations"] = resolve_demonstrations(
            config["demonstrations"], env_id, env_kwargs
        )
    learner = learner_class(config["learner"])(**params)
    expected: list[float] | None = [] if cell.expected_reward else None
    evaluation, iterations = config["evaluation"], config["iterations"]
    evaluations: list[dict[str, Any]] = []

    def callback(record: Any, trained: Any) -> None:
        if expected is not None:
            expected.append(normalised_expected_reward(trained.last_sample))
        if record.iteration % evaluation["every"] == 0 or record.iteration == iterations:
            evaluations.append({"iteration": record.iteration, **evaluate(
                env_id, env_kwargs, evaluation["episodes"], evaluation["seed"],
                learner_evaluation(config["learner"], trained),
            )})

    metric, higher = metric_of(env_id)
    env = training_env(env_id, env_kwargs, config["protocol"], learner.num_envs)
    try:
        history = learner.learn(env, iterations, config["seed"], callback=callback)
    finally:
        env.close()
    if len(history) != iterations or not evaluations or (
            evaluations[-1]["iteration"] != iterations):
        raise ValueError(
            f"invalid learner {config['learner']!r}: learn returned {len(history)} records, "
            f"expected one per iteration ({iterations}), each passed to the callback"
        )
    policy = None
    if cell.save_policy:
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "policy.json")
            learner.policy.save(path)
            policy = Path(path).read_text(encoding="utf-8")
    return {
        "metric": metric, "higher_is_better": higher,
        "history": [record.as_dict() for record in history],
        "evaluations": evaluations, "expected_reward": expected,
        "env_steps": history[-1].env_steps,
    }, policy


def _run_controller(cell: Cell) -> dict[str, Any]:
    config = cell.config
    env_id, env_kwargs, evaluation = config["env_id"], config["env_kwargs"], config["evaluation"]
    metric, higher = metric_of(env_id)
    name = config["controller"]
    policy = (factory_policy(name, import_attribute(name)) if is_spec(name)
              else controller_policy(name, env_id))
    greedy = evaluate(env_id, env_kwargs, evaluation["episodes"], evaluation["seed"], policy,
                      modes=("greedy",))["greedy"]
    return {
        "metric": metric, "higher_is_better": higher, "history": [],
        "evaluations": [{"iteration": 0, "greedy": greedy, "stochastic": dict(greedy)}],
        "expected_reward": None, "env_steps": 0,
    }


def _run_optimum(cell: Cell) -> dict[str, Any]:
    reference = optimal_steps(cell.config["env_id"])
    values = [float(v) for v in reference["per_start"]]
    metric, higher = metric_of(cell.config["env_id"])
    return {
        "metric": metric, "higher_is_better": higher, "history": [],
        "evaluations": [{"iteration": 0, "greedy": {"mean": float(sum(values) / len(values)),
                                                     "per_episode": values},
                         "stochastic": None}],
        "expected_reward": None, "env_steps": 0,
    }


def run_cell(cell: Cell) -> CellResult:
    """Run ``cell``: its result document (format version 1) and final policy (module docstring)."""
    started = time.perf_counter()
    policy = None
    kind = cell.config["kind"]
    if kind == "learner":
        numbers, policy = _run_learner(cell)
    elif kind == "controller":
        numbers = _run_controller(cell)
    elif kind == "optimum":
        numbers = _run_optimum(cell)
    else:
        raise ValueError(f"invalid cell kind {kind!r}: expected learner, controller or optimum")
    document = {
        "format_version": FORMAT_VERSION,
        "hash": config_hash(cell.config),
        "config": cell.config,
        "package_version": package_version(),
        "git_commit": git_commit(),
        "metric": numbers["metric"],
        "higher_is_better": numbers["higher_is_better"],
        "history": numbers["history"],
        "evaluations": numbers["evaluations"],
        "expected_reward": numbers["expected_reward"],
        "env_steps": int(numbers["env_steps"]),
        "wall_time": time.perf_counter() - started,
    }
    return CellResult(document, policy)
