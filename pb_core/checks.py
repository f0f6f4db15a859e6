"""The project's argument checks: each raises one ``ValueError`` line naming the bad value
and what was expected, before anything is changed.

Every bad argument, a seed included, raises ``ValueError`` (a seed of the wrong type is
a bad value of the argument ``seed``, like any other), so a caller catches one kind.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np


def is_int(value: Any) -> bool:
    """A Python or numpy integer, not a bool."""
    return isinstance(value, int | np.integer) and not isinstance(value, bool)


def check_seed(seed: Any) -> int:
    """A run's seed: a non-negative Python or numpy int."""
    if not is_int(seed) or seed < 0:
        raise ValueError(f"invalid seed {seed!r}: expected a non-negative int")
    return int(seed)


def check_positive_int(name: str, value: Any, minimum: int = 1) -> int:
    """An int >= ``minimum`` (a Python or numpy int, not a bool)."""
    if not is_int(value) or value < minimum:
        raise ValueError(f"invalid {name} {value!r}: expected an int >= {minimum}")
    return int(value)


def check_number(
    name: str, value: Any, low: float, high: float = np.inf, open_low: bool = False
) -> float:
    """A real number in ``[low, high]`` (``(low, high]`` with ``open_low``)."""
    ok = isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool)
    ok = ok and (value > low if open_low else value >= low) and value <= high
    if not ok:
        bound = f"> {low}" if open_low else f">= {low}"
        rest = f" and <= {high}" if np.isfinite(high) else ""
        raise ValueError(f"invalid {name} {value!r}: expected a number {bound}{rest}")
    return float(value)


def check_choice(name: str, value: Any, choices: Sequence[str], more: str = "") -> str:
    """``value`` if it is one of the strings ``choices``; ``more`` extends the message."""
    if not isinstance(value, str) or value not in choices:
        listed = ", ".join(repr(choice) for choice in choices)
        raise ValueError(f"invalid {name} {value!r}: expected one of {listed}{more}")
    return value
