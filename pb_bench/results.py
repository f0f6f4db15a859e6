"""The leaderboard's result files, the one owner of their format: the hash, the version,
the layout, writing a file, finding it again and reading it back checked. The runner
(:mod:`pb_bench.running`) writes them and the report (:mod:`pb_bench.reporting`) reads
them; neither defines any of this, and nothing here imports pandas.

**Format** (version :data:`FORMAT_VERSION`, 1). A result file is one cell of the
leaderboard, a JSON object::

    {"format_version": 1, "hash": "<16 hex>", "config": {...}, "package_version": ...,
     "git_commit": ..., "metric": ..., "higher_is_better": ..., "history": [...],
     "evaluations": [...], "expected_reward": [...] | null, "env_steps": ...,
     "wall_time": ..., "policy_file": "<figure>/<hash>.policy.json" (optional),
     "reused_from": "<figure>/<hash>.json" (optional)}

``config`` holds (:data:`CELL_KEYS`) figure (a :data:`FIGURE_NAME`), env_id,
env_kwargs, kind (one of :data:`KINDS`), learner, config, params, controller, label,
variant (the grid coordinates of Figures 1-3), protocol (one of :data:`PROTOCOLS`), seed,
iterations, n_trajectories, evaluation and demonstrations;
``policy_file`` names where the runner saved the cell's final policy, relative to the
results directory, and must be a file there; ``reused_from`` names the result of the
same run in another figure that the runner copied the numbers from
(:mod:`pb_bench.running.reuse`).

A learner's history holds iterations 1..``iterations`` in order; its **final score** is
the greedy evaluation mean at its last evaluation (``protocol.md``); a controller or the
optimum has one evaluation, at iteration 0, and an empty history. An evaluation's
``mean`` is a summary of its ``per_episode`` values, which must not be empty: a file
whose mean is not theirs (to :data:`MEAN_TOLERANCE`) was edited or damaged, and is
refused rather than reported with either number. :func:`read_result` checks all of it;
every problem with a file is one :class:`ResultFileError` line naming the file and the
field.

**Layout.** One file per cell, ``<results_dir>/<figure>/<hash>.json`` (default
``results_dir``: :data:`DEFAULT_RESULTS_DIR`, ``leaderboard/results``; a profile's:
:func:`profile_dirs`), ``hash`` being :func:`config_hash` of the cell's config: the first
16 hex digits of the SHA-256 of its canonical JSON (keys sorted, separators
``(",", ":")``, ASCII). A file whose hash is not its config's, whose name is not
``<hash>.json`` or whose folder is not its figure is an error, so a changed config is
never read as the old cell. Only files named ``<16 hex>.json`` one folder down are result
files (:data:`RESULT_NAME`); anything else there (a saved learner, a temporary file of an
atomic write) is not read. A figure that keeps its policies (``save_policies``) stores a
learner cell's final policy beside its result, ``<figure>/<hash>.policy.json``
(:func:`policy_path`): what ``learner.policy.save`` writes, the policy file of
:mod:`agents.policy` (the family and its preferences, no hyperparameters or training
state: the result's config holds those), and the result names it in ``policy_file``.
``agents.load_policy`` reads it, and also the learner files (``learner.save``) that the
cells kept before policy files existed, as the committed leaderboard's are.

**Writing.** Files are written to a temporary name beside their target and renamed
(:mod:`pb_core.files`), so a killed run leaves whole files and possibly a temporary
``.<name>.*.tmp`` file, never a partial result; the policy is written before its result,
since the result's existence is what marks the cell done. The files get the mode a plain
``open`` would give (0666 minus the umask: readable by the group as usual).

**Stale files.** A cell whose config changed has a new hash, so a new file; the old file
stays in the figure's folder but is no cell of the current expansion: :func:`collect`
reports it under ``ignored`` and never reads it as a result.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pb_core.files import write_atomically, write_json_atomically
from pb_core.schema import FieldChecker, is_number

if TYPE_CHECKING:  # named in annotations only: the runner's code is no part of the format
    from pb_bench.running.experiments import Cell

FORMAT_VERSION = 1
FIGURES: tuple[str, ...] = ("fig1", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7")
"""The figures of the paper: the shipped experiment files ``pb_bench/experiments/<figure>.toml``.
A user's directory of experiments holds figures of other names too (:data:`FIGURE_NAME`)."""
FIGURE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]*$")
"""A figure's name: a result's ``config.figure``, its folder, and the experiment file
``<figure>.toml`` its cells come from (letters, digits, ``_`` and ``-``, not first)."""
PROFILES: tuple[str, ...] = ("smoke", "paper")
"""The budgets every experiment file defines (:mod:`pb_bench.running.experiments`); each
profile's results have their own directory (:func:`profile_dirs`)."""
PROTOCOLS: tuple[str, ...] = ("paper", "authors")
"""A cell's training protocol (``config.protocol``): the paper's starts, or the authors'
fixed start (:mod:`pb_bench.running.envs`)."""
KINDS: tuple[str, ...] = ("learner", "controller", "optimum")
"""What a cell runs (``config.kind``)."""
CELL_KEYS: tuple[str, ...] = (
    "figure", "env_id", "env_kwargs", "kind", "learner", "config", "params", "controller",
    "label", "variant", "protocol", "seed", "iterations", "n_trajectories", "evaluation",
    "demonstrations",
)
"""The keys of a cell's config, in the order the runner writes them
(:mod:`pb_bench.running.experiments` builds the configs)."""
_HASH_FILE = r"[0-9a-f]{16}\.json"
RESULT_NAME = re.compile(rf"^{_HASH_FILE}$")
"""The name of a result file, ``<hash>.json``."""
REUSED_FROM = re.compile(rf"^{FIGURE_NAME.pattern[1:-1]}/{_HASH_FILE}$")
"""``reused_from``: the result file a copied result came from, ``<figure>/<hash>.json``
(:mod:`pb_bench.running.reuse`)."""
TEMPORARY_NAME = re.compile(r"^\..+\.tmp$")
"""The name of an atomic write's temporary file (:func:`pb_core.files.write_atomically`)."""
MEAN_TOLERANCE = 1e-9
"""How far an evaluation's ``mean`` may be from its per-episode values' mean (the
runner's ``numpy.mean`` and ``math.fsum`` differ in the last bits)."""
DEFAULT_OUT = Path("leaderboard")
"""Where the committed leaderboard lives: ``LEADERBOARD.md``, ``figures/``, ``results/``."""
DEFAULT_RESULTS_DIR = DEFAULT_OUT / "results"
"""The committed leaderboard's result files, the paper profile's."""

__all__ = [
    "CELL_KEYS",
    "DEFAULT_OUT",
    "DEFAULT_RESULTS_DIR",
    "FIGURES",
    "FIGURE_NAME",
    "FORMAT_VERSION",
    "KINDS",
    "PROFILES",
    "PROTOCOLS",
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
    "result_paths",
    "write_result",
]


class ResultFileError(ValueError):
    """A result file that cannot be read as a cell: one line naming the file and field."""


def config_hash(config: Mapping[str, Any]) -> str:
    """The cell's name: 16 hex digits of the SHA-256 of the config's canonical JSON."""
    text = json.dumps(config, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return hashlib.sha256(text.encode("ascii")).hexdigest()[:16]


def result_path(results_dir: str | os.PathLike, config: dict[str, Any]) -> Path:
    """``<results_dir>/<figure>/<hash>.json`` of the cell with ``config``."""
    return Path(results_dir) / config["figure"] / f"{config_hash(config)}.json"


def policy_path(results_dir: str | os.PathLike, config: dict[str, Any]) -> Path:
    """``<results_dir>/<figure>/<hash>.policy.json``, the cell's saved final learner."""
    return Path(results_dir) / config["figure"] / f"{config_hash(config)}.policy.json"


def result_paths(results_dir: str | os.PathLike) -> list[Path]:
    """The result files under ``results_dir``, sorted."""
    root = Path(results_dir)
    if not root.is_dir():
        raise ValueError(f"invalid results directory {str(root)!r}: not a directory")
    return sorted(
        path
        for folder in root.iterdir()
        if folder.is_dir()
        for path in folder.iterdir()
        if RESULT_NAME.match(path.name) and path.is_file()
    )


def profile_dirs(profile: str) -> tuple[Path, Path]:
    """Where a profile's result files and its report go by default: the paper profile's
    are the committed leaderboard (``leaderboard/results``, ``leaderboard/``); any other
    profile's live apart, under ``leaderboard/<profile>/``, so that a smoke run never
    mixes with the committed results."""
    if profile == "paper":
        return DEFAULT_RESULTS_DIR, DEFAULT_OUT
    return DEFAULT_OUT / profile / "results", DEFAULT_OUT / profile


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
    """The results of ``cells`` (:func:`pb_bench.running.experiments.expand`) under
    ``results_dir``, each checked (:func:`existing_result`)."""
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


# ----- reading one file, checked ---------------------------------------------------

class _Checker(FieldChecker):
    """The checks of one result file: every failure names the file and the field."""

    def __init__(self, path: Path) -> None:
        super().__init__(lambda field, problem: ResultFileError(
            f"invalid result file '{path}': field '{field}' {problem}"))

    def get(self, mapping: Mapping[str, Any], key: str, prefix: str, kind: str,
            nullable: bool = False) -> Any:
        """The field ``prefix + key`` of one of the JSON kinds ``int``, ``number`` (finite),
        ``str``, ``bool``, ``object``, ``list`` (or null, if ``nullable``)."""
        field = f"{prefix}{key}"
        value = self.present(mapping, key, field)
        if value is None and nullable:
            return None
        expected = f"{'an' if kind[0] in 'aeiou' else 'a'} {kind}{' or null' if nullable else ''}"
        if kind == "number":
            self.expect(is_number(value), field, value, expected)
            self.number(value, field)
        else:
            _READS[kind](self, value, field, expected=expected)
        return value

    def choice(self, mapping: Mapping[str, Any], key: str, prefix: str,
               choices: tuple[str, ...]) -> str:
        return self.string(self.get(mapping, key, prefix, "str"), f"{prefix}{key}", choices)

    def numbers(self, values: list[Any], field: str) -> None:
        for k, value in enumerate(values):
            self.number(value, f"{field}[{k}]")


_READS = {"int": FieldChecker.integer, "str": FieldChecker.string,
          "bool": FieldChecker.boolean, "object": FieldChecker.table, "list": FieldChecker.array}
"""The check of each JSON kind of :meth:`_Checker.get` but ``number``."""


def read_result(path: str | os.PathLike) -> dict[str, Any]:
    """One result file, checked (module docstring); :class:`ResultFileError` if not valid."""
    path = Path(path)
    check = _Checker(path)
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ResultFileError(
            f"invalid result file '{path}': not readable JSON ({error})"
        ) from None
    if not isinstance(document, dict):
        raise ResultFileError(f"invalid result file '{path}': expected a JSON object")
    version = check.get(document, "format_version", "", "int")
    if version != FORMAT_VERSION:
        raise check.fail(
            "format_version", f"is {version}, expected {FORMAT_VERSION} (the newest format)"
        )
    config = check.get(document, "config", "", "object")
    _check_config(check, config)
    digest = check.get(document, "hash", "", "str")
    expected = config_hash(config)
    if digest != expected:
        raise check.fail("hash", f"is {digest!r} but the config hashes to {expected!r}")
    if path.name != f"{digest}.json":
        raise check.fail("hash", f"is {digest!r} but the file is named {path.name!r}")
    if path.parent.name != config["figure"]:
        raise check.fail(
            "config.figure", f"is {config['figure']!r} but the file is in {path.parent.name!r}"
        )
    check.get(document, "package_version", "", "str")
    check.get(document, "git_commit", "", "str", nullable=True)
    check.get(document, "metric", "", "str")
    check.get(document, "higher_is_better", "", "bool")
    env_steps = check.get(document, "env_steps", "", "int")
    if env_steps < 0:
        raise check.fail("env_steps", f"is {env_steps}, expected an int >= 0")
    check.get(document, "wall_time", "", "number")
    _check_history(check, document, config)
    _check_evaluations(check, document, config)
    expected_reward = check.get(document, "expected_reward", "", "list", nullable=True)
    if expected_reward is not None:
        check.numbers(expected_reward, "expected_reward")
        if len(expected_reward) != config["iterations"]:
            raise check.fail(
                "expected_reward",
                f"holds {len(expected_reward)} values, expected one per iteration "
                f"({config['iterations']})",
            )
    if "reused_from" in document:
        # Provenance only: a copied result holds all its numbers, so it stays valid when
        # its source is not there (a figure's folder copied on its own).
        source = check.get(document, "reused_from", "", "str")
        if not REUSED_FROM.match(source) or source == f"{path.parent.name}/{path.name}":
            raise check.fail("reused_from", f"is {source!r}, expected another result file's "
                             "name, <figure>/<hash>.json")
    if "policy_file" in document:
        policy = check.get(document, "policy_file", "", "str")
        if not (path.parent.parent / policy).is_file():
            raise check.fail("policy_file", f"is {policy!r}, not a file in the results directory")
    return document


def _check_config(check: _Checker, config: dict[str, Any]) -> None:
    prefix = "config."
    figure = check.get(config, "figure", prefix, "str")
    if not FIGURE_NAME.match(figure):
        raise check.fail("config.figure", f"is {figure!r}, expected a figure's name (letters, "
                         "digits, _ and -)")
    check.get(config, "env_id", prefix, "str")
    check.get(config, "env_kwargs", prefix, "object")
    kind = check.choice(config, "kind", prefix, KINDS)
    learner = check.get(config, "learner", prefix, "str", nullable=True)
    check.get(config, "config", prefix, "str", nullable=True)
    check.get(config, "params", prefix, "object")
    controller = check.get(config, "controller", prefix, "str", nullable=True)
    if kind == "learner" and learner is None:
        raise check.fail(
            "config.learner", "is null, expected the learner's name for a learner cell"
        )
    if kind == "controller" and controller is None:
        raise check.fail("config.controller", "is null, expected the controller's name")
    if not check.get(config, "label", prefix, "str"):
        raise check.fail("config.label", "is empty, expected the row's name")
    check.get(config, "variant", prefix, "object")
    check.choice(config, "protocol", prefix, PROTOCOLS)
    for key in ("seed", "iterations", "n_trajectories"):
        if check.get(config, key, prefix, "int") < 0:
            raise check.fail(f"config.{key}", f"is {config[key]}, expected an int >= 0")
    check.get(config, "evaluation", prefix, "object")
    check.get(config, "demonstrations", prefix, "str", nullable=True)


def _check_history(check: _Checker, document: dict[str, Any], config: dict[str, Any]) -> None:
    history = check.get(document, "history", "", "list")
    expected = config["iterations"] if config["kind"] == "learner" else 0
    if len(history) != expected:
        raise check.fail("history", f"holds {len(history)} iterations, expected {expected}")
    for k, entry in enumerate(history):
        prefix = f"history[{k}]."
        if not isinstance(entry, dict):
            raise check.fail(f"history[{k}]", "is not an object")
        if check.get(entry, "iteration", prefix, "int") != k + 1:
            raise check.fail(f"{prefix}iteration", f"is {entry['iteration']}, expected {k + 1}")
        check.get(entry, "env_steps", prefix, "int")
        check.get(entry, "mean_metric", prefix, "number")


def _check_evaluations(check: _Checker, document: dict[str, Any], config: dict[str, Any]) -> None:
    evaluations = check.get(document, "evaluations", "", "list")
    if not evaluations:
        raise check.fail("evaluations", "is empty, expected at least one evaluation")
    if config["kind"] != "learner" and len(evaluations) != 1:
        raise check.fail(
            "evaluations", f"holds {len(evaluations)} entries, expected 1 for a reference row"
        )
    previous = -1
    for k, entry in enumerate(evaluations):
        prefix = f"evaluations[{k}]."
        if not isinstance(entry, dict):
            raise check.fail(f"evaluations[{k}]", "is not an object")
        iteration = check.get(entry, "iteration", prefix, "int")
        if iteration <= previous:
            raise check.fail(
                f"{prefix}iteration", f"is {iteration}, expected iterations in increasing order"
            )
        previous = iteration
        for mode in ("greedy", "stochastic"):
            result = check.get(entry, mode, prefix, "object", nullable=mode == "stochastic")
            if result is None:
                continue
            mean = check.get(result, "mean", f"{prefix}{mode}.", "number")
            field = f"{prefix}{mode}.per_episode"
            values = check.get(result, "per_episode", f"{prefix}{mode}.", "list")
            check.numbers(values, field)
            if not values:
                raise check.fail(field, "is empty, expected the value of each evaluation episode")
            recomputed = math.fsum(values) / len(values)
            if not math.isclose(mean, recomputed, rel_tol=MEAN_TOLERANCE, abs_tol=MEAN_TOLERANCE):
                raise check.fail(
                    f"{prefix}{mode}.mean", f"is {mean!r} but the mean of its {len(values)} "
                    f"per_episode values is {recomputed!r} (an edited or damaged file)"
                )
            if mode == "greedy" and "tie_fraction" in result:
                ties = check.get(result, "tie_fraction", f"{prefix}{mode}.", "number")
                if not 0.0 <= ties <= 1.0:
                    raise check.fail(f"{prefix}{mode}.tie_fraction",
                                     f"is {ties!r}, expected a fraction in [0, 1]")
    if config["kind"] == "learner" and previous != config["iterations"]:
        raise check.fail(
            "evaluations",
            f"end at iteration {previous}, expected an evaluation after the last iteration "
            f"({config['iterations']})",
        )
