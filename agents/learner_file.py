"""The learner file, format version 2: the JSON document ``Learner.save`` writes and
``Learner.load`` reads, and the checked reading of its fields (which the policy file of
:mod:`agents.policy` is read with too).

    {"format_version": 2,
     "learner": "policyboost",            # a name of agents.LEARNERS
     "params": {...},                     # every hyperparameter (get_params)
     "observation_shape": [1],            # of one observation of the env trained on
     "state": {...}}                      # the learned state, the learner's own fields

Every field is checked when the file is read, before a learner is built from it: the
document's here (:func:`read_learner_document`), the hyperparameters by the learner's
constructor, the state by the learner's ``_restore``, which reads it through
:class:`Fields`: types, shapes, ranges, finite numbers, and its consistency with
``params``, ``observation_shape`` and the numbers of actions. A problem is one
``ValueError`` line naming the file and the field, dotted (``state.q.weights``), and
what was expected; nothing is returned. A policy file's errors say ``invalid policy
file`` instead (the ``kind`` of :func:`file_error` and :class:`Fields`).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

import numpy as np

from pb_core.checks import is_int
from pb_core.schema import FieldChecker, is_finite_number

FORMAT_VERSION = 2
KEYS = ("learner", "params", "observation_shape", "state")
"""The keys of a learner file besides ``format_version``."""
LEARNER_FILE = "learner file"
"""What the errors call a learner file (:func:`file_error`)."""
SHOWN = 60
"""The longest value an error shows (a model text or a table is longer)."""

T = TypeVar("T")


def shown(value: Any) -> str:
    """``repr(value)``, cut to :data:`SHOWN` characters."""
    text = repr(value)
    return text if len(text) <= SHOWN else f"{text[: SHOWN - 3]}..."


def file_error(path: str | os.PathLike, detail: str, kind: str = LEARNER_FILE) -> ValueError:
    """The one-line error of a file of ``kind``: ``invalid learner file 'PATH': DETAIL``."""
    return ValueError(f"invalid {kind} {str(path)!r}: {detail}")


def read_json_object(path: str | os.PathLike, kind: str = LEARNER_FILE) -> dict[str, Any]:
    """The JSON object in the file ``path``, or the one-line error of a file of ``kind``
    that is not JSON or holds something else."""
    try:
        with open(path, encoding="utf-8") as stream:
            document = json.load(stream)
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise file_error(path, f"not JSON ({error})", kind) from None
    if not isinstance(document, dict):
        raise file_error(
            path, f"a JSON {type(document).__name__}: expected a JSON object", kind
        )
    return document


def read_learner_document(path: str | os.PathLike) -> dict[str, Any]:
    """The document of a learner file, its own fields checked (:func:`check_learner_document`)."""
    return check_learner_document(path, read_json_object(path))


def check_observation_shape(path: str | os.PathLike, shape: Any, kind: str) -> list[int]:
    """A file's ``observation_shape``: a list of ints >= 1."""
    if not isinstance(shape, list) or not all(is_int(k) and k >= 1 for k in shape):
        raise file_error(
            path, f"observation_shape {shown(shape)}: expected a list of ints >= 1", kind
        )
    return shape


def check_learner_document(path: str | os.PathLike, document: dict[str, Any]) -> dict[str, Any]:
    """The JSON object of a learner file, its own fields checked (module docstring): the
    format version, the learner's name, an object of ``params``, the observation shape (a
    list of ints >= 1) and an object ``state``."""
    for key in KEYS:
        if key not in document:
            raise file_error(path, f"{key} is missing: expected the keys {', '.join(KEYS)}")
    unknown = sorted(set(document) - {"format_version", *KEYS})
    if unknown:
        raise file_error(
            path, f"{unknown[0]}: not a field of a learner file (expected format_version, "
            f"{', '.join(KEYS)})"
        )
    if "format_version" not in document:
        raise file_error(path, f"format_version is missing: expected {FORMAT_VERSION}")
    version = document["format_version"]
    if version != FORMAT_VERSION or not is_int(version):
        raise file_error(path, f"format_version {shown(version)}: expected {FORMAT_VERSION}")
    if not isinstance(document["learner"], str):
        raise file_error(
            path, f"learner {shown(document['learner'])}: expected a learner's name"
        )
    check_observation_shape(path, document["observation_shape"], LEARNER_FILE)
    for key in ("params", "state"):
        if not isinstance(document[key], dict):
            raise file_error(path, f"{key} {shown(document[key])}: expected a JSON object")
    return document


class Fields:
    """One JSON object of a learner file (``state``, or one inside it), read field by
    field, each read checked and every problem one line naming the file and the dotted
    field (module docstring). The document itself is the object of ``name`` "" (its
    fields are named alone)."""

    def __init__(
        self, path: str | os.PathLike, name: str, values: Any,
        keys: Sequence[str] | None = None, kind: str = LEARNER_FILE,
    ):
        """``keys``: the fields the object holds and no other (:meth:`only`); ``kind``:
        what the errors call the file."""
        self.path, self.name, self.kind = path, name, kind
        self._check = FieldChecker(
            lambda key, problem: file_error(path, f"{self.field(key)} {problem}", kind),
            wording=lambda value, expected: f"{shown(value)}: expected {expected}",
        )
        if not isinstance(values, dict):
            raise file_error(
                path, f"{name or 'the document'} {shown(values)}: expected a JSON object", kind
            )
        self._values = values
        if keys is not None:
            self.only(keys)

    def __contains__(self, key: str) -> bool:
        return key in self._values

    def only(self, keys: Sequence[str]) -> None:
        """The error of a field that is not one of ``keys``."""
        unknown = sorted(set(self._values) - set(keys))
        if unknown:
            raise self.fail(
                unknown[0], f"{shown(self._values[unknown[0]])}: not a field here (expected "
                f"{', '.join(keys)})"
            )

    def field(self, key: str) -> str:
        """The dotted name of the field ``key`` (``state.model``)."""
        return f"{self.name}.{key}" if self.name else key

    def fail(self, key: str, problem: str) -> ValueError:
        """The error of the field ``key``: ``NAME.KEY PROBLEM``."""
        return self._check.fail(key, problem)

    def error(self, detail: str) -> ValueError:
        """An error of the file that is not one field's (two that disagree)."""
        return file_error(self.path, detail, self.kind)

    def get(self, key: str) -> Any:
        return self._check.present(self._values, key)

    def object(self, key: str, keys: Sequence[str] | None = None) -> Fields:
        """The JSON object in the field ``key`` (holding the fields ``keys``)."""
        return Fields(self.path, self.field(key), self.get(key), keys, self.kind)

    def integer(self, key: str, low: int, high: int | None = None) -> int:
        value = self.get(key)
        if high is None:
            return self._check.integer(value, key, low)
        self._check.expect(is_int(value) and low <= value <= high, key, value,
                           f"an int in {low}..{high}")
        return int(value)

    def number(self, key: str, low: float, high: float, what: str) -> float:
        """A finite number in ``(low, high]``; ``what`` says what it is."""
        value = self.get(key)
        self._check.expect(is_finite_number(value) and low < value <= high, key, value,
                           f"a number > {low} and <= {high}, {what}")
        return float(value)

    def finite(self, key: str, what: str) -> float:
        """Any finite number; ``what`` says what it is."""
        value = self.get(key)
        if (not isinstance(value, int | float) or isinstance(value, bool)
                or not np.isfinite(value)):
            raise self.fail(key, f"{shown(value)}: expected a finite number, {what}")
        return float(value)

    def text(self, key: str, what: str) -> str:
        return self._check.string(self.get(key), key, expected=f"a string, {what}")

    def array(
        self, key: str, shape: Sequence[int | str], what: str, integer: bool = False
    ) -> np.ndarray:
        """The nested list in ``key`` as a float64 array of finite numbers (int64 with
        ``integer``) of ``shape``, whose named entries (``"n_actions"``) take any size >= 1.
        ``what`` says what it holds."""
        value = self.get(key)
        kinds = "iu" if integer else "iuf"
        try:
            array = np.asarray(value)
        except (TypeError, ValueError):
            array = None
        if array is None or array.dtype.kind not in kinds:
            numbers = "ints" if integer else "numbers"
            raise self.fail(key, f"{shown(value)}: expected {numbers}, {what}")
        fits = array.ndim == len(shape) and all(
            size == want if isinstance(want, int) else size >= 1
            for size, want in zip(array.shape, shape, strict=False)
        )
        if not fits:
            expected = "(" + ", ".join(map(str, shape)) + ("," if len(shape) == 1 else "") + ")"
            raise self.fail(key, f"of shape {array.shape}: expected {expected}, {what}")
        if not integer and not np.isfinite(array).all():
            bad = array[~np.isfinite(array)][0]
            raise self.fail(key, f"holds {bad}: expected finite numbers, {what}")
        return array.astype(np.int64 if integer else np.float64)

    def checked(self, key: str, read: Callable[[], T]) -> T:
        """``read()``, a reading of the field ``key`` by other code (a model text's
        parser), its ValueError the field's error."""
        try:
            return read()
        except ValueError as error:
            raise file_error(self.path, f"{self.field(key)}: {error}", self.kind) from None


def read_box(state: Fields) -> tuple[np.ndarray, np.ndarray]:
    """The action box of a continuous learner's state: ``action_low`` and
    ``action_high``, finite, one of each per action dimension, high > low."""
    low = state.array("action_low", ("k",), "the action box's lower bound per dimension")
    high = state.array(
        "action_high", (len(low),),
        f"the action box's upper bound per dimension ({state.name}.action_low has {len(low)})",
    )
    if not (high > low).all():
        raise state.fail(
            "action_high", f"{high.tolist()}: expected above {state.name}.action_low "
            f"{low.tolist()}"
        )
    return low, high
