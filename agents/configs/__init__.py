"""Named configurations of the learners, as data (``agents/configs/<learner>.toml``).

A file's top-level tables are configurations, by name. A configuration's plain keys
are constructor arguments on every env; a sub-table named by an env id adds or
overrides arguments on that env, and an env without one gets the plain keys alone. A
configuration of sub-tables only (NPPG's tuned settings, which differ per domain) is
set per env: it names exactly the envs it has settings for. For example::

    [authors]
    objective = "ranking"

    [authors."CorridorWorld-PB-v0"]
    n_trajectories = 30

``named_params(learner, config, env_id)`` returns the arguments, checked against the
learner's constructor, ready for ``agents.make(learner, **params)``, which also takes
``config=`` and ``env_id=`` itself.
"""

from __future__ import annotations

import inspect
import tomllib
from importlib import resources
from typing import Any


def available(learner: str) -> tuple[str, ...]:
    """The names of ``learner``'s configurations (none: an empty tuple)."""
    return tuple(_read(learner)) if _has_file(learner) else ()


def configured_envs(learner: str, config: str) -> tuple[str, ...]:
    """The env ids with their own table in a configuration (none: an empty tuple)."""
    return tuple(k for k, v in _configuration(learner, config).items() if isinstance(v, dict))


def named_params(learner: str, config: str, env_id: str | None = None) -> dict[str, Any]:
    """The constructor arguments of ``learner``'s configuration ``config`` on ``env_id``."""
    table = _configuration(learner, config)
    params = {key: value for key, value in table.items() if not isinstance(value, dict)}
    per_env = configured_envs(learner, config)
    if env_id in per_env:
        params.update(table[env_id])
    elif per_env and not params:
        raise ValueError(
            f"invalid env_id {env_id!r} for configuration {config!r} of {learner!r}: "
            f"it is set per env, expected one of {', '.join(per_env)}"
        )
    from agents import LEARNERS

    accepted = set(inspect.signature(LEARNERS[learner]).parameters)
    unknown = sorted(set(params) - accepted)
    if unknown:
        raise ValueError(
            f"invalid configuration {learner}.toml [{config}]: unknown parameters "
            f"{', '.join(unknown)}, expected some of {', '.join(sorted(accepted))}"
        )
    return params


def _configuration(learner: str, config: str) -> dict[str, Any]:
    from agents import LEARNERS

    if learner not in LEARNERS:
        raise ValueError(
            f"unknown learner {learner!r}: expected one of {', '.join(sorted(LEARNERS))}"
        )
    if not _has_file(learner):
        raise ValueError(f"learner {learner!r} has no named configurations: use its defaults")
    tables = _read(learner)
    if config not in tables:
        raise ValueError(
            f"unknown configuration {config!r} of {learner!r}: expected one of "
            f"{', '.join(tables)}"
        )
    return tables[config]


def _has_file(learner: str) -> bool:
    return resources.files(__package__).joinpath(f"{learner}.toml").is_file()


def _read(learner: str) -> dict[str, Any]:
    text = resources.files(__package__).joinpath(f"{learner}.toml").read_text()
    try:
        tables = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"invalid configuration file {learner}.toml: {error}") from None
    malformed = [name for name, table in tables.items() if not isinstance(table, dict)]
    if malformed:
        raise ValueError(
            f"invalid configuration file {learner}.toml: {', '.join(malformed)} are not "
            "tables (every top-level entry is a named configuration)"
        )
    return tables
