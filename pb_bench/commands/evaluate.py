"""``pb-bench evaluate``: score any agent on the leaderboard's protocol and print the row it
would get.

``--agent`` names the agent, one of:

- **a saved policy**: a path to a file written by ``learner.save`` (``pb-bench train``)
  or ``learner.policy.save`` (a leaderboard cell's ``.policy.json``), read with
  ``agents.load_policy``;
- **``module:name``**: ``name`` (dots allowed, ``module:Class.attr``) in the importable
  module ``module`` (the current directory is importable), which is
  - a **class**: the controller protocol's ``Class(env, seed=...)`` (``seed`` passed if
    its constructor takes one), built on each evaluation's vector env, whose ``act(
    observations, deterministic=False)`` returns the actions of a batch; ``act`` gets
    ``deterministic`` (True for the greedy evaluation), and ``rows`` (which env rows the
    batch is of) and ``rng`` (a seeded generator: the evaluation's tie generator in the
    greedy mode, to break ties between actions of maximal preference uniformly at random
    as ``protocol.md`` asks; the stochastic evaluation's action generator) if it takes
    them;
  - an **object with an ``act`` method**, called the same way (built once, by you);
  - any other **callable**: a batch policy ``policy(observations) -> actions``, with
    ``observations`` of shape ``(n, *observation_shape)`` and ``actions`` ``(n,)`` ints
    (discrete) or ``(n, k)`` floats (continuous), used for both evaluations.

A ``module:name`` agent's actions are checked at every step
(:func:`pb_bench.running.user_code.check_actions`): an array of exactly ``(n,)`` ints in
the Discrete space or ``(n, k)`` finite numbers within the Box, else one line naming the
agent, the first bad action and what was expected; nothing is rounded, cast or
broadcast. An error raised by the agent's own code is one line too, saying that the
policy receives a batch.

The agent is evaluated exactly as every leaderboard row (:mod:`pb_bench.running.evaluation`):
the env with its leaderboard keywords, ``episodes`` held-out episodes from the
evaluation seed, greedy (the headline) and stochastic. The row printed gives the greedy
mean with its 95% bootstrap confidence interval over the episodes
(:func:`pb_bench.reporting.stats.summarize`), its IQM, the stochastic mean, the episodes, and the
share of the greedy decisions that were ties (a saved learner's; "–" for an agent whose
preferences the bench does not see).
"""

from __future__ import annotations

import argparse
import inspect
import os
import sys
from pathlib import Path
from typing import Any

import agents
import pb_envs
from pb_bench.commands.memory import check_episodes_fit
from pb_bench.reporting import stats
from pb_bench.running.evaluation import MakeDecide, evaluate, learner_policy, metric_of
from pb_bench.running.experiments import env_kwargs, evaluation_settings
from pb_bench.running.user_code import (
    act_decide,
    checked_decide,
    factory_policy,
    import_attribute,
)
from pb_core.checks import check_choice, check_positive_int


def _attribute(spec: str) -> Any:
    if ":" not in spec:
        raise ValueError(
            f"invalid agent {spec!r}: not a file, expected a saved learner's path or "
            "module:callable"
        )
    try:
        return import_attribute(spec)
    except ValueError as error:
        raise ValueError(f"invalid agent {spec!r}: {error}") from None


def agent_policy(spec: str) -> tuple[str, MakeDecide]:
    """(the row's label, the policy) of ``--agent spec`` (module docstring); the actions of
    a ``module:name`` agent are checked (:func:`pb_bench.running.user_code.check_actions`)."""
    if Path(spec).is_file():
        try:
            policy = agents.load_policy(spec)
        except OSError as error:
            raise ValueError(f"invalid agent {spec!r}: cannot read it ({error})") from None
        return f"{policy.learner} ({Path(spec).name})", learner_policy(policy)
    value = _attribute(spec)
    if inspect.isclass(value):
        return spec, factory_policy(spec, value)
    if callable(getattr(value, "act", None)):
        return spec, lambda env, mode, seed, ties: act_decide(
            spec, value.act, env, mode, seed, ties)
    if callable(value):
        return spec, lambda env, mode, seed, ties: checked_decide(
            spec, lambda states, rows: value(states), env
        )
    raise ValueError(
        f"invalid agent {spec!r}: {type(value).__name__} is not callable, expected a class, an "
        "object with act, or a policy(observations) -> actions"
    )


def evaluate_agent(
    env_id: str, spec: str, episodes: int | None = None,
    experiments_dir: str | os.PathLike | None = None,
) -> dict[str, Any]:
    """The leaderboard row of the agent ``spec`` on ``env_id``: label, metric, episodes,
    the greedy :class:`pb_bench.reporting.stats.Summary` and the stochastic mean, the evaluation."""
    check_choice("env id", env_id, pb_envs.ENV_IDS)
    settings = evaluation_settings("paper", experiments_dir)
    episodes = settings["episodes"] if episodes is None else episodes
    kwargs = env_kwargs(env_id, experiments_dir)
    check_episodes_fit("episodes", check_positive_int("episodes", episodes), env_id, kwargs)
    label, policy = agent_policy(spec)
    results = evaluate(env_id, kwargs, episodes, settings["seed"], policy)
    metric, higher_is_better = metric_of(env_id)
    return {
        "label": label, "env_id": env_id, "metric": metric,
        "higher_is_better": higher_is_better, "episodes": episodes,
        "seed": settings["seed"], "greedy": stats.summarize(results["greedy"]["per_episode"]),
        "stochastic": results["stochastic"]["mean"],
        "tie_fraction": results["greedy"].get("tie_fraction"), "evaluation": results,
    }


def format_row(row: dict[str, Any]) -> str:
    """The row as the leaderboard's Markdown table prints it, under a line saying how it
    was measured."""
    greedy = row["greedy"]
    ties = "–" if row["tie_fraction"] is None else f"{100 * row['tie_fraction']:.1f}%"
    better = "higher" if row["higher_is_better"] else "lower"
    return "\n".join((
        f"{row['env_id']}: {row['episodes']} held-out episodes (reset seed {row['seed']}, the "
        f"paper protocol's starts); {row['metric']}, {better} is better; greedy is the headline",
        f"| agent | {row['metric']} (greedy) | 95% CI | IQM | stochastic | episodes | "
        "greedy ties |",
        "|---|---|---|---|---|---|---|",
        f"| {row['label']} | {greedy.mean:.2f} | [{greedy.ci_low:.2f}, {greedy.ci_high:.2f}] | "
        f"{greedy.iqm:.2f} | {row['stochastic']:.2f} | {row['episodes']} | {ties} |",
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
