"""The leaderboard's result files, read and checked, as pandas tables for the report.

A result file is one cell of the leaderboard, ``<results>/<figure>/<hash>.json``, written
by the runner (format version 1)::

    {"format_version": 1, "hash": "<16 hex>", "config": {...}, "package_version": ...,
     "git_commit": ..., "metric": ..., "higher_is_better": ..., "history": [...],
     "evaluations": [...], "expected_reward": [...] | null, "env_steps": ...,
     "wall_time": ..., "policy_file": "<figure>/<hash>.policy.json" (optional),
     "reused_from": "<figure>/<hash>.json" (optional)}

``config`` holds figure, env_id, env_kwargs, kind (learner, controller or optimum),
learner, config, params, controller, label, variant (the grid coordinates of Figures
1-3), protocol, seed, iterations, n_trajectories, evaluation and demonstrations;
``policy_file``, where the runner saved the cell's final learner, is relative to
``<results>`` (:mod:`pb_bench.results`) and must be a file there; ``reused_from`` names
the result of the same run in another figure that the runner copied the numbers from
(:mod:`pb_bench.running.reuse`). The
**hash** is :func:`config_hash` of the config: the first 16 hex digits of the SHA-256 of
its canonical JSON (keys sorted, no spaces, ASCII); a file whose hash is not its
config's, whose name is not ``<hash>.json`` or whose folder is not its figure is an
error, so a changed config is never read as the old cell. Only files named
``<16 hex>.json`` one folder down are result files; anything else there (a saved
learner, a temporary file of an atomic write) is not read.

A learner's history holds iterations 1..``iterations`` in order; its **final score** is
the greedy evaluation mean at its last evaluation (``protocol.md``); a controller or the
optimum has one evaluation, at iteration 0, and an empty history. An evaluation's
``mean`` is a summary of its ``per_episode`` values, which must not be empty: a file
whose mean is not theirs (to :data:`MEAN_TOLERANCE`) was edited or damaged, and is
refused rather than reported with either number.

**Rows.** The cells of one leaderboard row share their figure, env, env keywords, kind,
label, protocol, variant and demonstrations, and differ only in their seed: cells that
share those but differ in another config field (results of two profiles in one folder,
say) are an error naming both files, never averaged together.

Every problem with a file is one :class:`ResultFileError` line naming the file and the
field.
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
from typing import Any

import pandas as pd

FORMAT_VERSION = 1
REUSED_FROM = re.compile(r"^fig[1-7]/[0-9a-f]{16}\.json$")
"""``reused_from``: the result file a copied result came from (:mod:`pb_bench.running.reuse`)."""
DEFAULT_OUT = Path("leaderboard")
"""Where the committed leaderboard lives: ``LEADERBOARD.md``, ``figures/``, ``results/``."""
DEFAULT_RESULTS = DEFAULT_OUT / "results"
FIGURES = ("fig1", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7")
KINDS = ("learner", "controller", "optimum")
PROTOCOLS = ("paper", "authors")
RESULT_NAME = re.compile(r"^[0-9a-f]{16}\.json$")
MEAN_TOLERANCE = 1e-9
"""How far an evaluation's ``mean`` may be from its per-episode values' mean (the
runner's ``numpy.mean`` and ``math.fsum`` differ in the last bits)."""

ROW_FIELDS = (
    "figure", "env_id", "env_kwargs", "kind", "label", "protocol", "variant", "demonstrations"
)
"""The config fields that name a leaderboard row (the seed varies within a row)."""


class ResultFileError(ValueError):
    """A result file that cannot be read as a cell: one line naming the file and field."""


def config_hash(config: Mapping[str, Any]) -> str:
    """The cell's name: 16 hex digits of the SHA-256 of the config's canonical JSON."""
    text = json.dumps(config, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return hashlib.sha256(text.encode("ascii")).hexdigest()[:16]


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


# ----- checking one file -----------------------------------------------------------

_TYPES: dict[str, tuple[type, ...]] = {
    "int": (int,),
    "number": (int, float),
    "str": (str,),
    "bool": (bool,),
    "object": (dict,),
    "list": (list,),
}


class _Checker:
    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, field: str, problem: str) -> None:
        raise ResultFileError(f"invalid result file '{self.path}': field '{field}' {problem}")

    def get(self, mapping: Mapping[str, Any], key: str, prefix: str, kind: str,
            nullable: bool = False) -> Any:
        field = f"{prefix}{key}"
        if key not in mapping:
            self.fail(field, "is missing")
        value = mapping[key]
        if value is None and nullable:
            return None
        is_bool = isinstance(value, bool)
        ok = isinstance(value, _TYPES[kind]) and (kind == "bool" or not is_bool)
        if ok and kind == "number" and not math.isfinite(value):
            self.fail(field, f"is {value!r}, expected a finite number")
        if not ok:
            expected = f"{'an' if kind[0] in 'aeiou' else 'a'} {kind}"
            self.fail(field, f"is {value!r}, expected {expected}{' or null' if nullable else ''}")
        return value

    def choice(self, mapping: Mapping[str, Any], key: str, prefix: str,
               choices: tuple[str, ...]) -> str:
        value = self.get(mapping, key, prefix, "str")
        if value not in choices:
            self.fail(f"{prefix}{key}", f"is {value!r}, expected one of {', '.join(choices)}")
        return value

    def numbers(self, values: list[Any], field: str) -> None:
        for k, value in enumerate(values):
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(
                value
            ):
                self.fail(f"{field}[{k}]", f"is {value!r}, expected a finite number")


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
        check.fail("format_version", f"is {version}, expected {FORMAT_VERSION} (the newest format)")
    config = check.get(document, "config", "", "object")
    _check_config(check, config)
    digest = check.get(document, "hash", "", "str")
    expected = config_hash(config)
    if digest != expected:
        check.fail("hash", f"is {digest!r} but the config hashes to {expected!r}")
    if path.name != f"{digest}.json":
        check.fail("hash", f"is {digest!r} but the file is named {path.name!r}")
    if path.parent.name != config["figure"]:
        check.fail(
            "config.figure", f"is {config['figure']!r} but the file is in {path.parent.name!r}"
        )
    check.get(document, "package_version", "", "str")
    check.get(document, "git_commit", "", "str", nullable=True)
    check.get(document, "metric", "", "str")
    check.get(document, "higher_is_better", "", "bool")
    env_steps = check.get(document, "env_steps", "", "int")
    if env_steps < 0:
        check.fail("env_steps", f"is {env_steps}, expected an int >= 0")
    check.get(document, "wall_time", "", "number")
    _check_history(check, document, config)
    _check_evaluations(check, document, config)
    expected_reward = check.get(document, "expected_reward", "", "list", nullable=True)
    if expected_reward is not None:
        check.numbers(expected_reward, "expected_reward")
        if len(expected_reward) != config["iterations"]:
            check.fail(
                "expected_reward",
                f"holds {len(expected_reward)} values, expected one per iteration "
                f"({config['iterations']})",
            )
    if "reused_from" in document:
        # Provenance only: a copied result holds all its numbers, so it stays valid when
        # its source is not there (a figure's folder copied on its own).
        source = check.get(document, "reused_from", "", "str")
        if not REUSED_FROM.match(source) or source == f"{path.parent.name}/{path.name}":
            check.fail("reused_from", f"is {source!r}, expected another result file's name, "
                       "<figure>/<hash>.json")
    if "policy_file" in document:
        policy = check.get(document, "policy_file", "", "str")
        if not (path.parent.parent / policy).is_file():
            check.fail("policy_file", f"is {policy!r}, not a file in the results directory")
    return document


def _check_config(check: _Checker, config: dict[str, Any]) -> None:
    prefix = "config."
    check.choice(config, "figure", prefix, FIGURES)
    check.get(config, "env_id", prefix, "str")
    check.get(config, "env_kwargs", prefix, "object")
    kind = check.choice(config, "kind", prefix, KINDS)
    learner = check.get(config, "learner", prefix, "str", nullable=True)
    check.get(config, "config", prefix, "str", nullable=True)
    check.get(config, "params", prefix, "object")
    controller = check.get(config, "controller", prefix, "str", nullable=True)
    if kind == "learner" and learner is None:
        check.fail("config.learner", "is null, expected the learner's name for a learner cell")
    if kind == "controller" and controller is None:
        check.fail("config.controller", "is null, expected the controller's name")
    if not check.get(config, "label", prefix, "str"):
        check.fail("config.label", "is empty, expected the row's name")
    check.get(config, "variant", prefix, "object")
    check.choice(config, "protocol", prefix, PROTOCOLS)
    for key in ("seed", "iterations", "n_trajectories"):
        if check.get(config, key, prefix, "int") < 0:
            check.fail(f"config.{key}", f"is {config[key]}, expected an int >= 0")
    check.get(config, "evaluation", prefix, "object")
    check.get(config, "demonstrations", prefix, "str", nullable=True)


def _check_history(check: _Checker, document: dict[str, Any], config: dict[str, Any]) -> None:
    history = check.get(document, "history", "", "list")
    expected = config["iterations"] if config["kind"] == "learner" else 0
    if len(history) != expected:
        check.fail("history", f"holds {len(history)} iterations, expected {expected}")
    for k, entry in enumerate(history):
        prefix = f"history[{k}]."
        if not isinstance(entry, dict):
            check.fail(f"history[{k}]", "is not an object")
        if check.get(entry, "iteration", prefix, "int") != k + 1:
            check.fail(f"{prefix}iteration", f"is {entry['iteration']}, expected {k + 1}")
        check.get(entry, "env_steps", prefix, "int")
        check.get(entry, "mean_metric", prefix, "number")


def _check_evaluations(check: _Checker, document: dict[str, Any], config: dict[str, Any]) -> None:
    evaluations = check.get(document, "evaluations", "", "list")
    if not evaluations:
        check.fail("evaluations", "is empty, expected at least one evaluation")
    if config["kind"] != "learner" and len(evaluations) != 1:
        check.fail(
            "evaluations", f"holds {len(evaluations)} entries, expected 1 for a reference row"
        )
    previous = -1
    for k, entry in enumerate(evaluations):
        prefix = f"evaluations[{k}]."
        if not isinstance(entry, dict):
            check.fail(f"evaluations[{k}]", "is not an object")
        iteration = check.get(entry, "iteration", prefix, "int")
        if iteration <= previous:
            check.fail(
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
                check.fail(field, "is empty, expected the value of each evaluation episode")
            recomputed = math.fsum(values) / len(values)
            if not math.isclose(mean, recomputed, rel_tol=MEAN_TOLERANCE, abs_tol=MEAN_TOLERANCE):
                check.fail(f"{prefix}{mode}.mean", f"is {mean!r} but the mean of its {len(values)} "
                           f"per_episode values is {recomputed!r} (an edited or damaged file)")
            if mode == "greedy" and "tie_fraction" in result:
                ties = check.get(result, "tie_fraction", f"{prefix}{mode}.", "number")
                if not 0.0 <= ties <= 1.0:
                    check.fail(f"{prefix}{mode}.tie_fraction",
                               f"is {ties!r}, expected a fraction in [0, 1]")
    if config["kind"] == "learner" and previous != config["iterations"]:
        check.fail(
            "evaluations",
            f"end at iteration {previous}, expected an evaluation after the last iteration "
            f"({config['iterations']})",
        )


# ----- the tables ------------------------------------------------------------------


@dataclass(frozen=True)
class Results:
    """The result files as tables; ``row`` (a string) names a cell's leaderboard row.

    - ``cells``: one row per cell: its row fields, display names, seed, budget, metric,
      final greedy and stochastic scores, the final greedy evaluation's tie fraction (NaN
      where it was not recorded: a reference row, or a learner evaluated before the tie
      rule of ``protocol.md``), env steps, wall time, policy file and path.
    - ``training``: one row per cell and iteration: ``value`` is the iteration's mean
      headline metric over its m sampled trajectories (the training curve).
    - ``evaluations``: one row per cell and evaluation: ``greedy``, ``stochastic`` means.
    - ``expected_reward``: one row per cell and iteration of the normalised expected
      reward (Figure 5's cells).
    """

    root: Path
    cells: pd.DataFrame
    training: pd.DataFrame
    evaluations: pd.DataFrame
    expected_reward: pd.DataFrame


def _canonical(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def _format_value(value: Any) -> str:
    if isinstance(value, float | int) and not isinstance(value, bool):
        return f"{value:g}"
    return value if isinstance(value, str) else json.dumps(value)


def variant_text(variant: Mapping[str, Any]) -> tuple[str, str]:
    """The grid coordinate as (key, value) text: ``("step_size", "0.5")``, or
    ``("pool_best/pool_uniform", "10/10")`` for several keys in their written order."""
    return "/".join(variant), "/".join(_format_value(v) for v in variant.values())


def env_kwargs_text(env_kwargs: Mapping[str, Any]) -> str:
    """``"k=v, ..."`` in sorted key order (empty for the default env)."""
    return ", ".join(f"{key}={json.dumps(env_kwargs[key])}" for key in sorted(env_kwargs))


def row_label(config: Mapping[str, Any]) -> str:
    """The label a row is shown with: the config's label, with the demonstrations named
    when the label does not say it uses them."""
    label, demonstrations = config["label"], config["demonstrations"]
    if demonstrations is not None and "demo" not in label.lower():
        return f"{label} + {demonstrations} demonstrations"
    return label


def load_results(
    results_dir: str | os.PathLike, paths: Sequence[Path] | None = None
) -> Results:
    """The result files ``paths`` (None: every one under ``results_dir``), sorted and
    checked, as :class:`Results`."""
    root = Path(results_dir)
    paths = result_paths(root) if paths is None else sorted(paths)
    if not paths:
        raise ValueError(
            f"no result files in {str(root)!r}: expected <figure>/<hash>.json files "
            "(run pb-bench leaderboard first)"
        )
    cells, training, evaluations, expected = [], [], [], []
    rows: dict[str, tuple[Path, dict[str, Any]]] = {}
    for path in paths:
        document = read_result(path)
        config = document["config"]
        row = _canonical({field: config[field] for field in ROW_FIELDS})
        _check_row(row, path, config, rows)
        seed = config["seed"]
        final = document["evaluations"][-1]
        variant_key, variant_value = variant_text(config["variant"])
        cells.append({
            "row": row,
            "figure": config["figure"],
            "env_id": config["env_id"],
            "env_kwargs": env_kwargs_text(config["env_kwargs"]),
            "kind": config["kind"],
            "learner": config["learner"],
            "config": config["config"],
            "controller": config["controller"],
            "label": row_label(config),
            "protocol": config["protocol"],
            "variant_key": variant_key,
            "variant": variant_value,
            "variant_values": tuple(config["variant"].values()),
            "demonstrations": config["demonstrations"],
            "seed": seed,
            "iterations": config["iterations"],
            "n_trajectories": config["n_trajectories"],
            "metric": document["metric"],
            "higher_is_better": document["higher_is_better"],
            "final": float(final["greedy"]["mean"]),
            "final_tie_fraction": float(final["greedy"].get("tie_fraction", float("nan"))),
            "final_stochastic": (
                float("nan") if final["stochastic"] is None else float(final["stochastic"]["mean"])
            ),
            "env_steps": document["env_steps"],
            "wall_time": float(document["wall_time"]),
            "package_version": document["package_version"],
            "git_commit": document["git_commit"],
            "policy_file": document.get("policy_file"),
            "reused_from": document.get("reused_from"),
            "path": path.relative_to(root).as_posix(),
        })
        training.extend(
            {"row": row, "seed": seed, "iteration": entry["iteration"],
             "env_steps": entry["env_steps"], "value": float(entry["mean_metric"])}
            for entry in document["history"]
        )
        evaluations.extend(
            {"row": row, "seed": seed, "iteration": entry["iteration"],
             "greedy": float(entry["greedy"]["mean"]),
             "stochastic": (float("nan") if entry["stochastic"] is None
                            else float(entry["stochastic"]["mean"]))}
            for entry in document["evaluations"]
        )
        expected.extend(
            {"row": row, "seed": seed, "iteration": k + 1, "value": float(value)}
            for k, value in enumerate(document["expected_reward"] or [])
        )
    return Results(
        root,
        pd.DataFrame(cells),
        pd.DataFrame(training, columns=["row", "seed", "iteration", "env_steps", "value"]),
        pd.DataFrame(evaluations, columns=["row", "seed", "iteration", "greedy", "stochastic"]),
        pd.DataFrame(expected, columns=["row", "seed", "iteration", "value"]),
    )


def _check_row(
    row: str, path: Path, config: dict[str, Any], rows: dict[str, tuple[Path, dict[str, Any]]]
) -> None:
    """Cells of one row differ in their seed only (two cells of one row and seed would be
    one config, one hash, one file)."""
    if row not in rows:
        rows[row] = (path, config)
        return
    first_path, first = rows[row]
    for field in sorted(set(first) | set(config)):
        if field != "seed" and first.get(field) != config.get(field):
            raise ResultFileError(
                f"invalid result file '{path}': field 'config.{field}' is "
                f"{_canonical(config.get(field))} but '{first_path}', a cell of the same "
                f"row ({row_label(config)}, {config['env_id']}, {config['figure']}), has "
                f"{_canonical(first.get(field))}: results of two configurations in one "
                "directory (keep one, or point --results to one)"
            )
