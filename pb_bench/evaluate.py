"""``pb-bench evaluate``: score any agent on the leaderboard's protocol and print the row it
would get.

``--agent`` names the agent, one of:

- **a saved learner**: a path to a file written by ``learner.save`` (``pb-bench train``,
  or a leaderboard cell's ``.policy.json``), read with ``agents.load``;
- **``module:name``**: ``name`` (dots allowed, ``module:Class.attr``) in the importable
  module ``module`` (the current directory is importable), which is
  - a **class**: the controller protocol's ``Class(env, seed=...)`` (``seed`` passed if
    its constructor takes one), built on each evaluation's vector env, whose ``act(
    observations, deterministic=False)`` returns the actions of a batch; ``act`` gets
    ``deterministic`` (True for the greedy evaluation), and ``rows`` (which env rows the
    batch is of) and ``rng`` (a seeded generator for the stochastic evaluation) if it
    takes them;
  - an **object with an ``act`` method**, called the same way (built once, by you);
  - any other **callable**: a batch policy ``policy(observations) -> actions``, with
    ``observations`` of shape ``(n, *observation_shape)`` and ``actions`` ``(n,)`` ints
    (discrete) or ``(n, k)`` floats (continuous), used for both evaluations.

The agent is evaluated exactly as every leaderboard row (:mod:`pb_bench.evaluation`):
the env with its leaderboard keywords, ``episodes`` held-out episodes from the
evaluation seed, greedy (the headline) and stochastic. The row printed gives the greedy
mean with its 95% bootstrap confidence interval over the episodes
(:func:`pb_bench.stats.summarize`), its IQM, the stochastic mean and the episodes.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

import agents
import pb_envs
from agents.episodes import Decide
from pb_bench import stats
from pb_bench.evaluation import MakeDecide, evaluate, learner_policy, metric_of
from pb_bench.experiments import env_kwargs, evaluation_settings
from pb_bench.memory import check_episodes_fit
from pb_core.checks import check_choice, check_positive_int


def _attribute(spec: str) -> Any:
    module_name, _, name = spec.partition(":")
    if not module_name or not name:
        raise ValueError(
            f"invalid agent {spec!r}: not a file, expected a saved learner's path or "
            "module:callable"
        )
    if "" not in sys.path:
        sys.path.insert(0, "")
    try:
        value: Any = importlib.import_module(module_name)
    except ImportError as error:
        raise ValueError(
            f"invalid agent {spec!r}: cannot import {module_name!r} ({error})"
        ) from None
    for part in name.split("."):
        if not hasattr(value, part):
            raise ValueError(f"invalid agent {spec!r}: {module_name!r} has no {name!r}")
        value = getattr(value, part)
    return value


def _act_caller(act: Any) -> Any:
    """``act`` called with the keywords its signature takes among deterministic, rows, rng."""
    try:
        accepted = set(inspect.signature(act).parameters)
    except (TypeError, ValueError):
        accepted = set()

    def call(states: np.ndarray, rows: np.ndarray, mode: str, rng: np.random.Generator):
        keywords = {"deterministic": mode == "greedy", "rows": rows, "rng": None
                    if mode == "greedy" else rng}
        return act(states, **{k: v for k, v in keywords.items() if k in accepted})

    return call


def agent_policy(spec: str) -> tuple[str, MakeDecide]:
    """(the row's label, the policy) of ``--agent spec`` (module docstring)."""
    if Path(spec).is_file():
        try:
            learner = agents.load(spec)
        except OSError as error:
            raise ValueError(f"invalid agent {spec!r}: cannot read it ({error})") from None
        return f"{learner.name} ({Path(spec).name})", learner_policy(learner)
    value = _attribute(spec)
    if inspect.isclass(value):
        takes_seed = "seed" in inspect.signature(value).parameters

        def build(env: Any, mode: str, seed: int) -> Decide:
            agent = value(env, seed=seed) if takes_seed else value(env)
            if not callable(getattr(agent, "act", None)):
                raise ValueError(f"invalid agent {spec!r}: its instances have no act method")
            call = _act_caller(agent.act)
            rng = np.random.default_rng(seed)
            return lambda states, rows: (call(states, rows, mode, rng), None, None)

        return spec, build
    if callable(getattr(value, "act", None)):
        call = _act_caller(value.act)

        def bind(env: Any, mode: str, seed: int) -> Decide:
            rng = np.random.default_rng(seed)
            return lambda states, rows: (call(states, rows, mode, rng), None, None)

        return spec, bind
    if callable(value):
        return spec, lambda env, mode, seed: lambda states, rows: (value(states), None, None)
    raise ValueError(
        f"invalid agent {spec!r}: {type(value).__name__} is not callable, expected a class, an "
        "object with act, or a policy(observations) -> actions"
    )


def evaluate_agent(
    env_id: str, spec: str, episodes: int | None = None,
    experiments_dir: str | os.PathLike | None = None,
) -> dict[str, Any]:
    """The leaderboard row of the agent ``spec`` on ``env_id``: label, metric, episodes,
    the greedy :class:`pb_bench.stats.Summary` and the stochastic mean, the evaluation."""
    check_choice("env id", env_id, pb_envs.ENV_IDS)
    settings = evaluation_settings("paper", experiments_dir)
    episodes = settings["episodes"] if episodes is None else episodes
    kwargs = env_kwargs(env_id, experiments_dir)
    check_episodes_fit("episodes", check_positive_int("episodes", episodes), env_id, kwargs)
    label, policy = agent_policy(spec)
    results = evaluate(env_id, kwargs, episodes, settings["seed"], policy)
    metric, higher_is_better = metric_of(env_id, kwargs)
    return {
        "label": label, "env_id": env_id, "metric": metric,
        "higher_is_better": higher_is_better, "episodes": episodes,
        "seed": settings["seed"], "greedy": stats.summarize(results["greedy"]["per_episode"]),
        "stochastic": results["stochastic"]["mean"], "evaluation": results,
    }


def format_row(row: dict[str, Any]) -> str:
    """The row as the leaderboard's Markdown table prints it, under a line saying how it
    was measured."""
    greedy = row["greedy"]
    better = "higher" if row["higher_is_better"] else "lower"
    return "\n".join((
        f"{row['env_id']}: {row['episodes']} held-out episodes (reset seed {row['seed']}, the "
        f"paper protocol's starts); {row['metric']}, {better} is better; greedy is the headline",
        f"| agent | {row['metric']} (greedy) | 95% CI | IQM | stochastic | episodes |",
        "|---|---|---|---|---|---|",
        f"| {row['label']} | {greedy.mean:.2f} | [{greedy.ci_low:.2f}, {greedy.ci_high:.2f}] | "
        f"{greedy.iqm:.2f} | {row['stochastic']:.2f} | {row['episodes']} |",
    ))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("env_id", choices=pb_envs.ENV_IDS, metavar="ENV_ID",
                        help=f"one of {', '.join(pb_envs.ENV_IDS)}")
    parser.add_argument("--agent", required=True, metavar="PATH_OR_MODULE:CALLABLE",
                        help="a saved learner file, or module:callable (see the description)")
    parser.add_argument("--episodes", type=int, metavar="N",
                        help="held-out episodes (default: the paper profile's)")


def run_from_args(args: argparse.Namespace, prog: str = "pb-bench evaluate") -> int:
    try:
        row = evaluate_agent(args.env_id, args.agent, args.episodes)
    except (ValueError, TypeError) as error:
        print(f"{prog}: error: {str(error).splitlines()[0]}", file=sys.stderr)
        return 2
    print(format_row(row))
    return 0
