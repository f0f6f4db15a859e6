"""The leaderboard's result files as pandas tables for the report.

The files are read and checked by :func:`pb_bench.results.read_result`, the format's
owner (its module docstring gives the format); here they become the report's
:class:`Results` tables, a row of the leaderboard being the cells that differ only in
their seed.

**Rows.** The cells of one leaderboard row share their figure, env, env keywords, kind,
label, protocol, variant and demonstrations, and differ only in their seed: cells that
share those but differ in another config field (results of two profiles in one folder,
say) are an error naming both files, never averaged together.

Every problem with a file is one :class:`~pb_bench.results.ResultFileError` line naming
the file and the field.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from pb_bench.results import ResultFileError, read_result, result_paths

ROW_FIELDS = (
    "figure", "env_id", "env_kwargs", "kind", "label", "protocol", "variant", "demonstrations"
)
"""The config fields that name a leaderboard row (the seed varies within a row)."""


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
