"""Paths for the tests of output checks."""

from __future__ import annotations

from pathlib import Path

import pytest


def unwritable_directory(tmp_path: Path) -> Path:
    """A directory no file can be created in: a read-only one, or, for root (whom the
    permission bits do not stop), /proc, where nobody creates files; the test is skipped
    when neither refuses a new file."""
    folder = tmp_path / "read-only"
    folder.mkdir()
    folder.chmod(0o555)
    for candidate in (folder, Path("/proc")):
        try:
            (candidate / "probe").touch()
        except OSError:
            return candidate
        (candidate / "probe").unlink()
    pytest.skip("no directory here refuses a new file")
