"""Named per-domain configurations of the learners, as data (``<learner>.toml``).

Each file holds one table per env id with constructor arguments; a learner's
constructor defaults stay the paper's generic settings. ``named_params(learner, env_id)``
returns the table, checked against the learner's constructor, ready for
``agents.make(learner, **params)``.
"""

from __future__ import annotations

import inspect
import tomllib
from importlib import resources
from typing import Any


def available(learner: str) -> tuple[str, ...]:
    """The env ids with a named configuration of ``learner`` (none: an empty tuple)."""
    return tuple(_read(learner)) if _has_file(learner) else ()


def named_params(learner: str, env_id: str) -> dict[str, Any]:
    """The named configuration of ``learner`` on ``env_id``."""
    from agents import LEARNERS

    if learner not in LEARNERS:
        raise ValueError(
            f"unknown learner {learner!r}: expected one of {', '.join(sorted(LEARNERS))}"
        )
    if not _has_file(learner):
        raise ValueError(f"learner {learner!r} has no named configurations: use its defaults")
    tables = _read(learner)
    if env_id not in tables:
        raise ValueError(
            f"no named configuration of {learner!r} for {env_id!r}: expected one of "
            f"{', '.join(tables)}"
        )
    params = dict(tables[env_id])
    accepted = set(inspect.signature(LEARNERS[learner]).parameters)
    unknown = sorted(set(params) - accepted)
    if unknown:
        raise ValueError(
            f"invalid configuration {learner}.toml [{env_id}]: unknown parameters "
            f"{', '.join(unknown)}, expected some of {', '.join(sorted(accepted))}"
        )
    return params


def _has_file(learner: str) -> bool:
    return resources.files(__package__).joinpath(f"{learner}.toml").is_file()


def _read(learner: str) -> dict[str, Any]:
    text = resources.files(__package__).joinpath(f"{learner}.toml").read_text()
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"invalid configuration file {learner}.toml: {error}") from None
