"""The demonstration file format, version 1: one ``.npz`` file of whole episodes, readable
by numpy alone (``numpy.load(path)``; no pickled objects, so ``allow_pickle=False``).

A file holds these arrays (episode ``k`` = 0, 1, ...):

- ``metadata``: a 0-d unicode array, a JSON document (below);
- ``actions_<k>``: little-endian int64, shape ``(length,)``: the action of every step;
- ``rewards_<k>``: little-endian float64, shape ``(length,)``: the reward of every step;
- ``probabilities_<k>`` (optional): little-endian float64, shape ``(length,)``, in
  (0, 1]: the probability with which the demonstrator chose each action (a scripted
  controller knows it; absent for a person, whose choices count as probability 1).

The JSON document::

    {"format": "policyboost-bench-demos", "format_version": 1,
     "episodes": [
       {"env_id": "PacMan-PB-v0",
        "env_kwargs": {"obs_type": "features", "decision": "tick", "ghosts": "random"},
        "package_version": "0.1.0",   # of policyboost-bench, at recording time
        "seed": 1234,                 # the reset seed of the episode
        "source": "human",            # or the name of the scripted controller
        "length": 1834,               # steps, the length of the arrays
        "score": 2410.0,              # the headline metric (below)
        "terminated": true, "truncated": false, "goal_reached": false,
        "sha256": {"actions": "...", "rewards": "..."},   # of each array's bytes
        "details": {...}}             # optional: free-form facts about the recording
     ]}

``env_kwargs`` are the env's constructor keywords (``gymnasium.make(env_id,
**env_kwargs)``), all of them, defaults included, so that a change of default cannot
change a replay; never ``render_mode``. ``score`` is the episode's headline metric by
the env's :class:`~pb_core.scoring.EpisodeScoring` (Ms. Pac-Man: the game score;
the classic domains: steps to goal, the horizon if not reached). Every stored episode
is finished: terminated or truncated on its last step. The ``sha256`` digests guard the
arrays against edits that a replay could not see (an action changed into another one
with the same effect); the replay (:mod:`demos.replay`) guards the rest.

:func:`save` writes a file atomically (:mod:`pb_core.files`); :func:`read` validates
one and returns its :class:`Episode` records without replaying them. Every problem is
one :class:`DemoFileError` naming the file, the episode and the field, raised before
anything is returned.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.metadata
import inspect
import json
import os
import zipfile
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

import pb_envs
from pb_core.checks import is_int
from pb_core.files import write_atomically
from pb_core.schema import FieldChecker

FORMAT = "policyboost-bench-demos"
FORMAT_VERSION = 1
ACTIONS_DTYPE = np.dtype("<i8")
FLOAT_DTYPE = np.dtype("<f8")
ARRAYS = ("actions", "rewards", "probabilities")
"""The per-episode arrays; ``probabilities`` is optional."""
REQUIRED_FIELDS = (
    "env_id", "env_kwargs", "package_version", "seed", "source", "length", "score",
    "terminated", "truncated", "goal_reached", "sha256",
)
OPTIONAL_FIELDS = ("details",)
NPY_MAGIC = b"\x93NUMPY"
"""The first bytes of a ``.npy`` file (one array)."""
ZIP_MAGICS = (b"PK\x03\x04", b"PK\x05\x06")
"""The first bytes of a zip archive (with members, or empty): what ``numpy.load`` reads
as a ``.npz`` file."""


def package_version() -> str:
    """The installed version of policyboost-bench (what a new recording stores)."""
    return importlib.metadata.version("policyboost-bench")


class DemoFileError(ValueError):
    """One problem of a demonstration file (or of episodes to save): which file, which
    episode, which field, and what is wrong, in one line."""

    def __init__(self, where: str, episode: int | None, field_name: str, problem: str):
        self.where, self.episode, self.field, self.problem = where, episode, field_name, problem
        place = "" if episode is None else f"episode {episode}, "
        super().__init__(f"invalid {where}: {place}field {field_name!r}: {problem}")


@dataclass(frozen=True, eq=False)
class Episode:
    """One recorded episode: what the file stores (module docstring), as Python values.

    ``probabilities`` is None for a person's episode. ``details`` is free-form JSON.
    """

    env_id: str
    env_kwargs: dict[str, Any]
    seed: int
    source: str
    actions: np.ndarray
    rewards: np.ndarray
    score: float
    terminated: bool
    truncated: bool
    goal_reached: bool
    probabilities: np.ndarray | None = None
    package_version: str = field(default_factory=package_version)
    details: dict[str, Any] = field(default_factory=dict)

    @property
    def length(self) -> int:
        return len(self.actions)


def constructor_kwargs(env_id: str, given: dict[str, Any] | None = None) -> dict[str, Any]:
    """Every constructor keyword of ``env_id``'s env but ``render_mode``: ``given``
    over the constructor's defaults (what a recording pins, module docstring)."""
    entry_point = gym.spec(env_id).entry_point
    module, name = entry_point.split(":")
    constructor = getattr(importlib.import_module(module), name)
    pinned = {
        key: parameter.default
        for key, parameter in inspect.signature(constructor).parameters.items()
        if key not in ("self", "render_mode") and parameter.default is not inspect.Parameter.empty
    }
    unknown = sorted(set(given or {}) - set(pinned))
    if unknown:
        raise ValueError(
            f"invalid env_kwargs {given!r}: {env_id} has no keyword {unknown[0]!r} "
            f"(expected some of {', '.join(sorted(pinned))})"
        )
    return {**pinned, **(given or {})}


def digest(array: np.ndarray) -> str:
    """The SHA-256 of an array's bytes (C order), as stored in ``sha256``."""
    return hashlib.sha256(np.ascontiguousarray(array).tobytes()).hexdigest()


class _Checker(FieldChecker):
    """The checks of one episode, each raising a :class:`DemoFileError` for it."""

    def __init__(self, where: str, index: int, action_spaces: dict[str, Any]):
        super().__init__(
            lambda field_name, problem: DemoFileError(where, index, field_name, problem),
            wording=lambda value, expected: f"{value!r} is not {expected}", missing="missing",
        )
        self.index, self.action_spaces = index, action_spaces

    def metadata(self, record: Any) -> dict[str, Any]:
        if not isinstance(record, dict):
            raise self.fail("episodes", f"expected a JSON object, got {type(record).__name__}")
        for name in REQUIRED_FIELDS:
            self.present(record, name)
        unknown = sorted(set(record) - set(REQUIRED_FIELDS) - set(OPTIONAL_FIELDS))
        if unknown:
            raise self.fail(unknown[0], "not a field of format version 1")
        self.string(record["env_id"], "env_id", non_empty=True)
        if record["env_id"] not in gym.registry:
            raise self.fail(
                "env_id",
                f"{record['env_id']!r} is not a registered env id (expected one of "
                f"{', '.join(pb_envs.ENV_IDS)})",
            )
        self.string(record["package_version"], "package_version", non_empty=True)
        self.string(record["source"], "source", non_empty=True)
        self.json_object(record["env_kwargs"], "env_kwargs")
        self.integer(record["seed"], "seed", 0, expected="a non-negative int")
        self.integer(record["length"], "length", 1)
        self.number(record["score"], "score")
        for flag in ("terminated", "truncated", "goal_reached"):
            self.boolean(record[flag], flag)
        if not (record["terminated"] or record["truncated"]):
            raise self.fail(
                "terminated", "the episode is neither terminated nor truncated: not finished"
            )
        if record["goal_reached"] and not record["terminated"]:
            raise self.fail("goal_reached", "true, but the episode did not terminate")
        self.json_object(record["sha256"], "sha256")
        self.json_object(record.get("details", {}), "details")
        self.action_space(record["env_id"], record["env_kwargs"])
        return record

    def json_object(self, value: Any, name: str) -> None:
        if not isinstance(value, dict):
            raise self.fail(name, f"expected a JSON object, got {value!r}")

    def action_space(self, env_id: str, env_kwargs: dict[str, Any]) -> spaces.Discrete:
        key = json.dumps([env_id, env_kwargs], sort_keys=True)
        if key not in self.action_spaces:
            if "render_mode" in env_kwargs:
                raise self.fail("env_kwargs", "render_mode is not an env keyword to store")
            try:
                constructor_kwargs(env_id, env_kwargs)
                env = gym.make(env_id, disable_env_checker=True, **env_kwargs)
            except (TypeError, ValueError) as error:
                raise self.fail(
                    "env_kwargs", f"{env_kwargs!r} does not make {env_id}: {error}"
                ) from None
            space = env.action_space
            env.close()
            if not isinstance(space, spaces.Discrete):
                raise self.fail("env_id", f"{env_id} has actions {space}: expected Discrete")
            self.action_spaces[key] = space
        return self.action_spaces[key]

    def arrays(self, record: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
        length = record["length"]
        for name in ARRAYS:
            if name not in arrays:
                if name == "probabilities":
                    continue
                raise self.fail(name, f"the array {name}_{self.index} is missing")
            array = arrays[name]
            dtype = ACTIONS_DTYPE if name == "actions" else FLOAT_DTYPE
            if array.dtype != dtype:
                raise self.fail(name, f"dtype {array.dtype}: expected {dtype} ({dtype.name})")
            if array.shape != (length,):
                raise self.fail(
                    name, f"shape {array.shape}: expected ({length},), the episode's length"
                )
            if name != "actions" and not np.isfinite(array).all():
                step = int(np.flatnonzero(~np.isfinite(array))[0])
                raise self.fail(name, f"{array[step]!r} at step {step} is not finite")
        space = self.action_space(record["env_id"], record["env_kwargs"])
        actions = arrays["actions"]
        bad = (actions < space.start) | (actions >= space.start + space.n)
        if bad.any():
            step = int(np.flatnonzero(bad)[0])
            raise self.fail(
                "actions", f"{int(actions[step])} at step {step} is not an action of {space}"
            )
        probabilities = arrays.get("probabilities")
        if probabilities is not None and ((probabilities <= 0) | (probabilities > 1)).any():
            step = int(np.flatnonzero((probabilities <= 0) | (probabilities > 1))[0])
            raise self.fail(
                "probabilities", f"{probabilities[step]!r} at step {step} is not in (0, 1]"
            )
        if sorted(record["sha256"]) != sorted(arrays):
            raise self.fail(
                "sha256", f"digests of {sorted(record['sha256'])}: expected of {sorted(arrays)}"
            )
        for name, array in arrays.items():
            if record["sha256"][name] != digest(array):
                raise self.fail(
                    name, "its SHA-256 is not the one recorded: the array was changed"
                )


def _episode_record(episode: Episode) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    arrays = {"actions": np.asarray(episode.actions), "rewards": np.asarray(episode.rewards)}
    if episode.probabilities is not None:
        arrays["probabilities"] = np.asarray(episode.probabilities)
    record = {
        "env_id": episode.env_id,
        "env_kwargs": episode.env_kwargs,
        "package_version": episode.package_version,
        "seed": episode.seed,
        "source": episode.source,
        "length": len(arrays["actions"]),
        "score": episode.score,
        "terminated": episode.terminated,
        "truncated": episode.truncated,
        "goal_reached": episode.goal_reached,
        "sha256": {name: digest(array) for name, array in arrays.items()},
    }
    if episode.details:
        record["details"] = episode.details
    return record, arrays


def save(path: str | os.PathLike, episodes: Sequence[Episode]) -> None:
    """Write ``episodes`` to ``path`` (a ``.npz`` name) atomically, after checking each
    as :func:`read` would; a bad episode is a :class:`DemoFileError` and writes nothing."""
    path = Path(path)
    where = f"demo episodes to save to '{path}'"
    if path.suffix != ".npz":
        raise DemoFileError(where, None, "path", f"{str(path)!r} does not end in .npz")
    if not episodes:
        raise DemoFileError(where, None, "episodes", "no episode to save")
    records, arrays = [], {}
    action_spaces: dict[str, Any] = {}
    for index, episode in enumerate(episodes):
        record, episode_arrays = _episode_record(episode)
        checker = _Checker(where, index, action_spaces)
        try:
            json.dumps(record)
        except (TypeError, ValueError) as error:
            raise checker.fail("metadata", f"not JSON-serialisable: {error}") from None
        checker.metadata(record)
        checker.arrays(record, episode_arrays)
        records.append(record)
        arrays.update({f"{name}_{index}": array for name, array in episode_arrays.items()})
    document = {"format": FORMAT, "format_version": FORMAT_VERSION, "episodes": records}
    arrays["metadata"] = np.array(json.dumps(document, indent=1))

    def write(stream: Any) -> None:
        np.savez_compressed(stream, **arrays)

    write_atomically(path, write)


def _load_arrays(path: Path, where: str) -> dict[str, np.ndarray]:
    """The arrays of a ``.npz`` file. What is not a zip archive is refused by its first
    bytes, as ``numpy.load`` tells them apart: it would read a ``.npy`` file as one array
    and try anything else as a pickle."""
    if path.is_dir():
        raise DemoFileError(where, None, "path", "a directory: expected a .npz file")
    if not path.is_file():
        raise DemoFileError(where, None, "path", "no such file")
    try:
        with open(path, "rb") as stream:
            magic = stream.read(len(NPY_MAGIC))
    except OSError as error:
        raise DemoFileError(where, None, "path", f"not a readable .npz file ({error})") from None
    if not magic.startswith(ZIP_MAGICS):
        what = "a single .npy array" if magic == NPY_MAGIC else "not a zip archive"
        raise DemoFileError(
            where, None, "path",
            f"not a readable .npz file ({what}: expected a .npz archive of arrays, as "
            "numpy.savez writes)",
        )
    try:
        with np.load(path, allow_pickle=False) as npz:
            return {name: npz[name] for name in npz.files}
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile, zlib.error) as error:
        raise DemoFileError(where, None, "path", f"not a readable .npz file ({error})") from None


def read(path: str | os.PathLike) -> list[Episode]:
    """The validated episodes of a demonstration file, not replayed (:func:`demos.load`
    replays them). Raises one :class:`DemoFileError` for the first problem found."""
    path = Path(path)
    where = f"demo file '{path}'"
    arrays = _load_arrays(path, where)
    if "metadata" not in arrays:
        raise DemoFileError(where, None, "metadata", "the array 'metadata' is missing")
    text = arrays.pop("metadata")
    if text.dtype.kind != "U" or text.shape != ():
        raise DemoFileError(
            where, None, "metadata", f"a {text.dtype} array of shape {text.shape}: expected "
            "a 0-d unicode array holding JSON"
        )
    try:
        document = json.loads(str(text))
    except json.JSONDecodeError as error:
        raise DemoFileError(where, None, "metadata", f"not JSON ({error})") from None
    if not isinstance(document, dict) or document.get("format") != FORMAT:
        raise DemoFileError(where, None, "format", f"expected {FORMAT!r}")
    version = document.get("format_version")
    if version != FORMAT_VERSION or not is_int(version):
        raise DemoFileError(
            where, None, "format_version",
            f"{version!r}: this version of demos reads format version {FORMAT_VERSION}",
        )
    records = document.get("episodes")
    if not isinstance(records, list) or not records:
        raise DemoFileError(where, None, "episodes", "expected a non-empty JSON list")
    expected = {f"{name}_{k}" for k in range(len(records)) for name in ARRAYS}
    unexpected = sorted(set(arrays) - expected)
    if unexpected:
        raise DemoFileError(where, None, unexpected[0], "an array that no episode has")
    action_spaces: dict[str, Any] = {}
    episodes = []
    for index, record in enumerate(records):
        checker = _Checker(where, index, action_spaces)
        checker.metadata(record)
        episode_arrays = {
            name: arrays[f"{name}_{index}"] for name in ARRAYS if f"{name}_{index}" in arrays
        }
        checker.arrays(record, episode_arrays)
        episodes.append(
            Episode(
                env_id=record["env_id"],
                env_kwargs=record["env_kwargs"],
                seed=int(record["seed"]),
                source=record["source"],
                actions=episode_arrays["actions"],
                rewards=episode_arrays["rewards"],
                score=float(record["score"]),
                terminated=record["terminated"],
                truncated=record["truncated"],
                goal_reached=record["goal_reached"],
                probabilities=episode_arrays.get("probabilities"),
                package_version=record["package_version"],
                details=record.get("details", {}),
            )
        )
    return episodes
