"""A user's own code on the bench: agents, learners and controllers named ``module:name``.

One place reads such a name and runs what it names, for ``pb-bench evaluate --agent``
(:mod:`pb_bench.commands.evaluate`) and for the experiment rows
(:mod:`pb_bench.running.experiments`: ``learner = "module:Class"``, ``controller =
"module:callable"``):

- :func:`import_attribute`: ``name`` (dots allowed, ``module:Class.attr``) in the
  importable module ``module``; the current directory is importable (and, for an
  experiment row, its experiments directory);
- :func:`check_actions`: a batch of actions is exactly a batch of the env's actions, or
  one line naming the agent, the first bad action and what was expected; nothing is
  rounded, cast or broadcast;
- :func:`act_decide`: an ``act(observations, deterministic=False)`` called with the
  keywords it takes among ``deterministic``, ``rows`` and ``rng`` (the greedy mode's
  ``rng`` is the evaluation's tie generator, ``protocol.md``; the stochastic mode's a
  generator of the action seed), its actions checked, an error of its own code one line;
- :func:`factory_policy`: a class or factory ``(env, seed)`` built on each evaluation's
  env, whose object acts so (the controller protocol);
- :func:`learner_class` and :func:`learner_evaluation`: a learner of ``agents.LEARNERS``
  or a class of the learner protocol (:data:`LEARNER_METHODS`, described in
  :mod:`pb_bench.running.experiments`), and how the bench evaluates one.
"""

from __future__ import annotations

import importlib
import inspect
import sys
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

import agents
from agents.episodes import Decide
from pb_bench.running.evaluation import EpisodeTies, MakeDecide, learner_policy, tie_generator

LEARNER_METHODS = ("get_params", "learn", "act", "save", "load")
"""The methods a learner class named ``module:Class`` must have (the learner protocol)."""


def is_spec(name: str) -> bool:
    """Whether ``name`` names user code, ``module:name``, rather than a name of the package."""
    return ":" in name


def import_attribute(spec: str) -> Any:
    """What ``module:name`` names (module docstring), or a one-line ValueError saying why
    it cannot be had (the caller names the spec)."""
    module_name, _, name = spec.partition(":")
    if not module_name or not name:
        raise ValueError(f"{spec!r} is not of the form module:name")
    if "" not in sys.path:
        sys.path.insert(0, "")
    try:
        value: Any = importlib.import_module(module_name)
    except ImportError as error:
        raise ValueError(f"cannot import {module_name!r} ({error})") from None
    for part in name.split("."):
        if not hasattr(value, part):
            raise ValueError(f"{module_name!r} has no {name!r}")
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


def checked_decide(spec: str, act: Callable[[np.ndarray, np.ndarray], Any], env: Any) -> Decide:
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


def act_decide(spec: str, act: Any, env: Any, mode: str, seed: int, ties: EpisodeTies) -> Decide:
    """``act`` (module docstring) as the ``decide`` of one evaluation mode, checked."""
    call = _act_caller(act)
    rng = _agent_generator(mode, seed, ties)
    return checked_decide(spec, lambda states, rows: call(states, rows, mode, rng), env)


def factory_policy(spec: str, factory: Callable[..., Any]) -> MakeDecide:
    """The agent a class or factory ``factory(env, seed=...)`` builds on each evaluation's
    env (``seed``, the action seed, passed if it takes one), whose ``act`` plays."""
    try:
        takes_seed = "seed" in inspect.signature(factory).parameters
    except (TypeError, ValueError):
        takes_seed = False

    def build(env: Any, mode: str, seed: int, ties: EpisodeTies) -> Decide:
        agent = factory(env, seed=seed) if takes_seed else factory(env)
        if not callable(getattr(agent, "act", None)):
            raise ValueError(f"invalid agent {spec!r}: what it builds has no act method")
        return act_decide(spec, agent.act, env, mode, seed, ties)

    return build


def learner_class(name: str) -> type:
    """The learner ``name``: one of ``agents.LEARNERS``, or ``module:Class``, a class with
    the methods :data:`LEARNER_METHODS`; else a one-line ValueError."""
    if not is_spec(name):
        if name not in agents.LEARNERS:
            raise ValueError(f"is {name!r}, expected one of {', '.join(sorted(agents.LEARNERS))} "
                             "or module:Class")
        return agents.LEARNERS[name]
    try:
        value = import_attribute(name)
    except ValueError as error:
        raise ValueError(f"is {name!r}, which names no learner class: {error}") from None
    if not inspect.isclass(value):
        raise ValueError(f"is {name!r}, a {type(value).__name__}, expected a learner class")
    missing = [method for method in LEARNER_METHODS if not callable(getattr(value, method, None))]
    if missing:
        raise ValueError(f"is {name!r}, a class without {', '.join(missing)}, expected the "
                         f"learner protocol's methods {', '.join(LEARNER_METHODS)}")
    return value


def learner_evaluation(spec: str, learner: Any) -> MakeDecide:
    """How the bench evaluates a trained learner: its ``policy`` when that has the
    family's ``greedy(observations, tie_uniforms)`` (each tie broken by its episode's own
    uniform, :func:`pb_bench.running.evaluation.learner_policy`), else its ``act`` with the
    tie generator as ``rng`` in the greedy mode (:func:`act_decide`), its actions checked."""
    policy = getattr(learner, "policy", None)
    if callable(getattr(policy, "greedy", None)):
        return learner_policy(policy)
    return lambda env, mode, seed, ties: act_decide(spec, learner.act, env, mode, seed, ties)
