"""Typed reading of a document's fields: the one checker of the project's file formats
(the result files, the experiment files, the demonstration files, the learner files),
each problem one line naming the field, its value and what was expected.

A format makes a :class:`FieldChecker` per document with its own error and words:

- ``error(field, problem)``: the format's exception, whose message names the file (and
  the episode, the dotted path) its own way; the checker adds nothing to it;
- ``wording(value, expected)``: how a bad value reads, :func:`is_expected` by default
  (``is -1, expected an int >= 0``; a demonstration file says ``-1 is not ...``);
- ``missing``: the problem of an absent field (``is missing`` by default).

Each check takes the value and the field's name for the message and returns the value,
or raises the format's error for the first problem, before anything is returned. The
rules are those of JSON and TOML values: a bool is never an int nor a number, a number
is finite only if it is neither NaN nor infinite (JSON's ``NaN`` and ``Infinity``,
TOML's ``nan`` and ``inf``), and numpy's ints and floats count as ints and numbers
(what a format writes before it checks its own records). numpy and the stdlib only.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from pb_core.checks import is_int

Wording = Callable[[Any, str], str]
"""``(value, expected) -> problem``: how a format words a bad value."""


def is_expected(value: Any, expected: str) -> str:
    """The default wording: ``is <value!r>, expected <expected>``."""
    return f"is {value!r}, expected {expected}"


def is_number(value: Any) -> bool:
    """A Python or numpy int or float, not a bool."""
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(
        value, bool
    )


def is_finite_number(value: Any) -> bool:
    """A number (:func:`is_number`) that is neither NaN nor infinite (an int always is)."""
    return is_number(value) and (is_int(value) or math.isfinite(value))


class FieldChecker:
    """The checks of one document, each failure the format's error (module docstring)."""

    def __init__(
        self,
        error: Callable[[str, str], Exception],
        wording: Wording = is_expected,
        missing: str = "is missing",
    ) -> None:
        self._error, self._wording, self._missing = error, wording, missing

    def fail(self, field: str, problem: str) -> Exception:
        """The format's error of ``field`` for ``problem``, to raise."""
        return self._error(field, problem)

    def expect(self, ok: bool, field: str, value: Any, expected: str) -> None:
        """Nothing when ``ok``; else the error that ``field`` is ``value``, not ``expected``."""
        if not ok:
            raise self.fail(field, self._wording(value, expected))

    def present(self, mapping: Mapping[str, Any], key: str, field: str | None = None) -> Any:
        """``mapping[key]``, or the error that the field (``field``, default ``key``) is
        missing."""
        if key not in mapping:
            raise self.fail(key if field is None else field, self._missing)
        return mapping[key]

    def integer(
        self, value: Any, field: str, minimum: int | None = None, *, expected: str | None = None
    ) -> int:
        """An int (>= ``minimum``); ``expected`` default: ``an int``, ``an int >= m``."""
        if expected is None:
            expected = "an int" if minimum is None else f"an int >= {minimum}"
        self.expect(is_int(value) and (minimum is None or value >= minimum), field, value,
                    expected)
        return int(value)

    def number(self, value: Any, field: str, *, expected: str = "a finite number") -> float:
        """A finite number (:func:`is_finite_number`)."""
        self.expect(is_finite_number(value), field, value, expected)
        return float(value)

    def string(
        self, value: Any, field: str, choices: Sequence[str] | None = None, *,
        non_empty: bool = False, expected: str | None = None,
    ) -> str:
        """A string (``non_empty``: not ``""``), one of ``choices`` if given; ``expected``
        default: ``a string``, ``a non-empty string``; a string that is not a choice is
        expected to be ``one of a, b``."""
        if expected is None:
            expected = "a non-empty string" if non_empty else "a string"
        self.expect(isinstance(value, str) and (bool(value) or not non_empty), field, value,
                    expected)
        if choices is not None:
            self.expect(value in choices, field, value, f"one of {', '.join(choices)}")
        return value

    def boolean(self, value: Any, field: str, *, expected: str = "a bool") -> bool:
        """``True`` or ``False`` (not 0 or 1)."""
        self.expect(isinstance(value, bool), field, value, expected)
        return value

    def table(self, value: Any, field: str, *, expected: str = "an object") -> dict[str, Any]:
        """A JSON object, a TOML table: a dict."""
        self.expect(isinstance(value, dict), field, value, expected)
        return value

    def array(self, value: Any, field: str, *, expected: str = "a list") -> list[Any]:
        """A JSON or TOML array: a list."""
        self.expect(isinstance(value, list), field, value, expected)
        return value
