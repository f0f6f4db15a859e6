"""The one-line errors of the Pac-Man envs' string options."""

from __future__ import annotations

from collections.abc import Sequence


def check_one_of(kind: str, value: object, options: Sequence[str], more: str = "") -> str:
    """``value`` if it is one of ``options``, else ``invalid <kind> ...: expected one of ...``."""
    if not isinstance(value, str) or value not in options:
        listed = ", ".join(repr(option) for option in options)
        raise ValueError(f"invalid {kind} {value!r}: expected one of {listed}{more}")
    return value
