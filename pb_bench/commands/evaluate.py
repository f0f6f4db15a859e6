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

A ``module:name`` agent's actions are checked at every step (:func:`check_actions`):
an array of exactly ``(n,)`` ints in the Discrete space or ``(n, k)`` finite numbers
within the Box, else one line naming the agent, the first bad action and what was
expected; nothing is rounded, cast or broadcast. An error raised by the agent's own code
is one line too, saying that the policy receives a batch.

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
import importlib
import inspect
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import agents
import pb_envs
from agents.episodes import Decide
from pb_bench.commands.memory import check_episodes_fit
from pb_bench.reporting import stats
from pb_bench.running.evaluation import (
    EpisodeTies,
    MakeDecide,
    evaluate,
    learner_policy,
    metric_of,
    tie_generator,
)
from pb_bench.running.experiments import env_kwargs, evaluation_settings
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
        keywords = {"deterministic": mode == "greedy", "rows": rows, "rng": rng}
        return act(states, **{k: v for k, v in keywords.items() if k in accepted})

    return call


def _agent_generator(mode: str, seed: int, ties: EpisodeTies) -> np.random.Generator:
    """The ``rng`` an agent's ``act`` gets: the evaluation's tie generator in the greedy
    mode (``protocol.md``: ties broken from the evaluation's seeds, never a training
    stream), a generator of the action seed in the stochastic mode."""
    return tie_generator(ties.seed) if mode == "greedy" else np.random.default_rng(seed)


def _batch_shape(space: gym.Space, n: int) -> tuple[int, ...]:
    return (n,) if isinstance(space, gym.spaces.Discrete) else (n, *space.shape)


def _expected_actions(space: gym.Space, n: int) -> str:
    kind = "int" if isinstance(space, gym.spaces.Discrete) else "float"
    return (f"expected {kind} actions in {space}, an array of shape {_batch_shape(space, n)} for "
            f"the batch of {n} observations")


def _value(array: np.ndarray, index: int) -> str:
    value = array[index]
    return repr(value.tolist() if isinstance(value, np.ndarray | np.generic) else value)


def check_actions(spec: str, actions: Any, space: gym.Space, n: int) -> np.ndarray:
    """The agent ``spec``'s ``actions`` for a batch of ``n`` observations, if they are
    exactly actions of ``space`` (the env's single action space): an array of shape
    ``(n, *action_shape)``, of ints in a Discrete space (as Gymnasium's
    ``Discrete.contains`` reads it: a float, even 1.0, is no action), of finite ints or
    floats within a Box's bounds; else a one-line ValueError naming the agent, the first
    bad action and what was expected. Nothing is converted: 1.9 is never played as 1."""
    expected = _expected_actions(space, n)
    try:
        array = np.asarray(actions)
    except (TypeError, ValueError) as error:
        raise ValueError(
            f"invalid actions from agent {spec!r}: not an array ({error}), {expected}"
        ) from None
    discrete = isinstance(space, gym.spaces.Discrete)
    if array.shape != _batch_shape(space, n):
        raise ValueError(f"invalid actions of shape {array.shape} from agent {spec!r}: {expected}")
    if array.dtype.kind not in ("iu" if discrete else "iuf"):
        inside = np.zeros(n, dtype=np.bool_)
    elif discrete:
        inside = (array >= space.start) & (array < space.start + space.n)
    else:
        inside = (np.isfinite(array) & (array >= space.low) & (array <= space.high)).reshape(
            n, -1).all(axis=1)
    if not inside.all():
        index = int(np.flatnonzero(~inside)[0])
        raise ValueError(
            f"invalid action {_value(array, index)} ({array.dtype}) from agent {spec!r}: "
            f"{expected}"
        )
    return array


def _checked(spec: str, act: Callable[[np.ndarray, np.ndarray], Any], env: Any) -> Decide:
    """The agent's batch policy ``act(states, rows)`` as the evaluation's ``decide``, its
    actions checked (:func:`check_actions`); an error raised by the agent's own code is one
    line that says what the agent is given and must return (the first guess of a new user
    is a policy of one observation)."""
    space = env.single_action_space

    def decide(states: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, None, None]:
        try:
            actions = act(states, rows)
        except Exception as error:
            detail = str(error).splitlines()[0] if str(error) else "no message"
            raise ValueError(
                f"invalid agent {spec!r}: it raised {type(error).__name__} ({detail}) on a batch "
                f"of observations of shape {states.shape}: the policy receives a batch "
                f"(n, *observation_shape) and must return a batch of n actions, "
                f"{_expected_actions(space, len(states))}"
            ) from error
        return check_actions(spec, actions, space, len(states)), None, None

    return decide


def agent_policy(spec: str) -> tuple[str, MakeDecide]:
    """(the row's label, the policy) of ``--agent spec`` (module docstring); the actions of
    a ``module:name`` agent are checked (:func:`check_actions`)."""
    if Path(spec).is_file():
        try:
            policy = agents.load_policy(spec)
        except OSError as error:
            raise ValueError(f"invalid agent {spec!r}: cannot read it ({error})") from None
        return f"{policy.learner} ({Path(spec).name})", learner_policy(policy)
    value = _attribute(spec)
    if inspect.isclass(value):
        takes_seed = "seed" in inspect.signature(value).parameters

        def build(env: Any, mode: str, seed: int, ties: EpisodeTies) -> Decide:
            agent = value(env, seed=seed) if takes_seed else value(env)
            if not callable(getattr(agent, "act", None)):
                raise ValueError(f"invalid agent {spec!r}: its instances have no act method")
            call = _act_caller(agent.act)
            rng = _agent_generator(mode, seed, ties)
            return _checked(spec, lambda states, rows: call(states, rows, mode, rng), env)

        return spec, build
    if callable(getattr(value, "act", None)):
        call = _act_caller(value.act)

        def bind(env: Any, mode: str, seed: int, ties: EpisodeTies) -> Decide:
            rng = _agent_generator(mode, seed, ties)
            return _checked(spec, lambda states, rows: call(states, rows, mode, rng), env)

        return spec, bind
    if callable(value):
        return spec, lambda env, mode, seed, ties: _checked(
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
