"""Editable copies of the shipped experiment files for the leaderboard tests."""

from __future__ import annotations

import shutil
from pathlib import Path

from pb_bench.running.experiments import SHIPPED


def copy_experiments(tmp_path: Path) -> Path:
    """A copy of ``pb_bench/experiments/*.toml`` in ``tmp_path / "experiments"``."""
    folder = tmp_path / "experiments"
    shutil.copytree(Path(str(SHIPPED)), folder)
    return folder


def edit(path: Path, old: str, new: str) -> None:
    """Replace the first ``old`` (which must be there) by ``new`` in the file."""
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
