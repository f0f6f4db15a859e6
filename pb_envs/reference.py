"""The computed optimum of each classic domain: steps to goal over 200 seeded starts.

``reference.json`` is written by ``benchmarks/optimal_steps.py --write`` (its docstring
gives the methods: dynamic programming for Corridor World, a grid-deduplicated
breadth-first search for Mountain Car and Acrobot, whose figures are achievable upper
bounds). The leaderboard prints these next to the learners.
"""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path
from typing import Any

REFERENCE_PATH = Path(__file__).with_name("reference.json")


@cache
def _load() -> dict[str, dict[str, Any]]:
    with REFERENCE_PATH.open() as file:
        return json.load(file)


def optimal_steps(env_id: str) -> dict[str, Any]:
    """The stored optimum of ``env_id``: method, grid resolution, seed, number of starts,
    mean, median, min, max and the per-start values (a fresh copy)."""
    references = _load()
    if env_id not in references:
        raise ValueError(
            f"unknown env id {env_id!r}: expected one of {', '.join(sorted(references))}"
        )
    return json.loads(json.dumps(references[env_id]))
