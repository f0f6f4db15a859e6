"""The leaderboard's result files: where a cell's result lives, writing it, finding it again.

Layout. One JSON file per cell, ``<results_dir>/<figure>/<hash>.json`` (default
``results_dir``: :data:`DEFAULT_RESULTS_DIR`, ``leaderboard/results``), ``hash`` being
:func:`config_hash` of the cell's config: the first 16 hex digits of the SHA-256 of its
canonical JSON (keys sorted, separators ``(",", ":")``). A figure that keeps its
policies (``save_policies``) stores a learner cell's final learner beside it,
``<figure>/<hash>.policy.json`` (``agents.load`` reads it), and the result names it in
``policy_file``, relative to ``results_dir``. The format (version 1), its reader and
its checks are :mod:`pb_bench.reporting.tables`'s (:func:`read_result`).

Writing. Files are written to a temporary name beside their target and renamed
(:mod:`pb_core.files`), so a killed run leaves whole files and possibly a temporary
``.<name>.*.tmp`` file, never a partial result; the policy is written before its result,
since the result's existence is what marks the cell done. The files get the mode a plain
``open`` would give (0666 minus the umask: readable by the group as usual).

Stale files. A cell whose config changed has a new hash, so a new file; the old file
stays in the figure's folder but is no cell of the current expansion: :func:`collect`
reports it under ``ignored`` and never reads it as a result.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pb_bench.reporting.tables import (
    DEFAULT_OUT,
    DEFAULT_RESULTS,
    FORMAT_VERSION,
    RESULT_NAME,
    ResultFileError,
    config_hash,
    read_result,
)
from pb_bench.running.experiments import Cell
from pb_core.files import write_atomically, write_json_atomically

DEFAULT_RESULTS_DIR = DEFAULT_RESULTS


def profile_dirs(profile: str) -> tuple[Path, Path]:
    """Where a profile's result files and its report go by default: the paper profile's
    are the committed leaderboard (``leaderboard/results``, ``leaderboard/``); any other
    profile's live apart, under ``leaderboard/<profile>/``, so that a smoke run never
    mixes with the committed results."""
    if profile == "paper":
        return DEFAULT_RESULTS, DEFAULT_OUT
    return DEFAULT_OUT / profile / "results", DEFAULT_OUT / profile

TEMPORARY_NAME = re.compile(r"^\..+\.tmp$")
"""The name of an atomic write's temporary file (:func:`pb_core.files.write_atomically`)."""

__all__ = [
    "DEFAULT_RESULTS_DIR",
    "FORMAT_VERSION",
    "Collection",
    "ResultFileError",
    "collect",
    "config_hash",
    "existing_result",
    "policy_path",
    "profile_dirs",
    "read_result",
    "remove_temporary_files",
    "result_path",
    "write_result",
]


def result_path(results_dir: str | os.PathLike, config: dict[str, Any]) -> Path:
    """``<results_dir>/<figure>/<hash>.json`` of the cell with ``config``."""
    return Path(results_dir) / config["figure"] / f"{config_hash(config)}.json"


def policy_path(results_dir: str | os.PathLike, config: dict[str, Any]) -> Path:
    """``<results_dir>/<figure>/<hash>.policy.json``, the cell's saved final learner."""
    return Path(results_dir) / config["figure"] / f"{config_hash(config)}.policy.json"


def write_result(
    results_dir: str | os.PathLike, document: dict[str, Any], policy: str | None = None
) -> Path:
    """Write a cell's result (and its policy's file text, if any) atomically; its path."""
    config = document["config"]
    if document["hash"] != config_hash(config):
        raise ValueError(
            f"invalid result document: hash {document['hash']!r}, but the config hashes to "
            f"{config_hash(config)!r}"
        )
    if policy is not None:
        path = policy_path(results_dir, config)
        write_atomically(path, lambda stream: stream.write(policy.encode("utf-8")))
        document = {**document, "policy_file": path.relative_to(results_dir).as_posix()}
    target = result_path(results_dir, config)
    write_json_atomically(target, document)
    return target


def existing_result(
    results_dir: str | os.PathLike, config: dict[str, Any]
) -> dict[str, Any] | None:
    """The checked result of the cell with ``config``, or None if it has none yet.

    A file that is there but not a valid result of exactly this config is a
    :class:`ResultFileError` (delete it to have the cell run again).
    """
    path = result_path(results_dir, config)
    if not path.exists():
        return None
    document = read_result(path)
    if document["config"] != config:
        raise ResultFileError(
            f"invalid result file '{path}': field 'config' is not the config of the cell it is "
            "named after (delete the file to run the cell again)"
        )
    return document


def remove_temporary_files(results_dir: str | os.PathLike) -> list[Path]:
    """Delete the temporary files that killed runs left in the figures' folders; their paths.

    Only safe while no other run writes there (the runner holds its lock).
    """
    root = Path(results_dir)
    removed = []
    if root.is_dir():
        for folder in sorted(p for p in root.iterdir() if p.is_dir()):
            for path in sorted(folder.iterdir()):
                if TEMPORARY_NAME.match(path.name) and path.is_file():
                    path.unlink()
                    removed.append(path)
    return removed


@dataclass(frozen=True)
class Collection:
    """The result files of an expansion: ``results`` (documents, in the expansion's order),
    ``missing`` (the configs of the cells not run yet) and ``ignored`` (result files in the
    expansion's figure folders that are no cell of it: results of a changed config or of
    another profile)."""

    results: list[dict[str, Any]]
    missing: list[dict[str, Any]]
    ignored: list[Path]


def collect(results_dir: str | os.PathLike, cells: Sequence[Cell]) -> Collection:
    """The results of ``cells`` (:func:`pb_bench.running.experiments.expand`) under ``results_dir``,
    each checked (:func:`existing_result`)."""
    results, missing, expected = [], [], set()
    for cell in cells:
        expected.add(result_path(results_dir, cell.config))
        document = existing_result(results_dir, cell.config)
        if document is None:
            missing.append(cell.config)
        else:
            results.append(document)
    figures = sorted({cell.config["figure"] for cell in cells})
    ignored = sorted(
        path
        for figure in figures
        if (Path(results_dir) / figure).is_dir()
        for path in (Path(results_dir) / figure).iterdir()
        if RESULT_NAME.match(path.name) and path not in expected
    )
    return Collection(results, missing, ignored)
