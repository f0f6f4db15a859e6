"""Cells that are the same run are run once.

The paper's figures share runs: Figure 1's PolicyBoost at its default learning rate,
Figure 2's at its default depth and Figure 3's at its default pools are Figure 4's
PolicyBoost (default) on Mountain Car and Acrobot, seed for seed. Two cells are the same
run when their configs agree on everything but what only names them in a figure
(:data:`NAMING_KEYS`: the figure, the row's label and the grid value's description, which
the params already hold). A run is deterministic given that config (``protocol.md``: every
draw comes from the seed), so its numbers serve every cell of its identity.

- A pending cell whose run is done in another figure gets a copy of that result with its
  own config and hash, and ``reused_from``: the source's file, relative to the results
  directory. What the cell keeps besides the numbers follows the cell: Figure 5's
  expected reward and a saved policy are copied when it asks for them (and the source
  can only serve it if it has them); otherwise they are left out.
- Pending cells of one identity with no done source run once, as a representative that
  keeps what any of them asks for; the others are derived from its result.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pb_bench.results import config_hash, result_path
from pb_bench.running.experiments import Cell

NAMING_KEYS = ("figure", "label", "variant")
"""Config keys that name a run in its figure without changing what is computed."""


def run_identity(config: Mapping[str, Any]) -> str:
    """The canonical text of what a cell computes: its config without :data:`NAMING_KEYS`."""
    return json.dumps({k: v for k, v in config.items() if k not in NAMING_KEYS},
                      sort_keys=True, separators=(",", ":"))


def can_serve(document: Mapping[str, Any], cell: Cell) -> bool:
    """Whether ``document`` (a result of the same run) holds what ``cell`` keeps."""
    if cell.expected_reward and document.get("expected_reward") is None:
        return False
    return not (cell.save_policy and "policy_file" not in document)


def derived_result(
    cell: Cell, source: Mapping[str, Any], results_dir: str | Path, policy: str | None
) -> tuple[dict[str, Any], str | None]:
    """``cell``'s result from ``source``, a result of the same run written under
    ``results_dir`` (module docstring), with the policy file text ``policy`` if the cell
    keeps one: the document and the policy text to write with it."""
    document = {key: value for key, value in source.items()
                if key not in ("policy_file", "reused_from")}
    document["config"] = cell.config
    document["hash"] = config_hash(cell.config)
    if not cell.expected_reward:
        document["expected_reward"] = None
    origin = source.get("reused_from")
    if origin is None:
        origin = result_path(results_dir, source["config"]).relative_to(results_dir).as_posix()
    document["reused_from"] = origin
    return document, policy if cell.save_policy else None


def representatives(pending: Sequence[Cell]) -> dict[str, tuple[Cell, Cell, list[Cell]]]:
    """The pending cells by run identity: the first cell of the identity, the cell to run
    for it (the first, keeping what any of them keeps) and the others, derived from it."""
    groups: dict[str, list[Cell]] = {}
    for cell in pending:
        groups.setdefault(run_identity(cell.config), []).append(cell)
    return {
        identity: (cells[0], dataclasses.replace(
            cells[0],
            expected_reward=any(c.expected_reward for c in cells),
            save_policy=any(c.save_policy for c in cells),
        ), cells[1:])
        for identity, cells in groups.items()
    }


def own_result(cell: Cell, document: dict[str, Any], policy: str | None
               ) -> tuple[dict[str, Any], str | None]:
    """A representative's result as its own cell keeps it (what it computed for the
    others besides, left out)."""
    if not cell.expected_reward:
        document = {**document, "expected_reward": None}
    return document, policy if cell.save_policy else None
