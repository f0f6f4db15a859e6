"""pb_bench's stages (pb_bench/__init__.py): the runner imports no reporting and no pandas,
and the result format has one owner."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import pb_bench

PACKAGE = Path(pb_bench.__file__).parent
RUNNER = [*sorted((PACKAGE / "running").glob("*.py")), PACKAGE / "results.py"]
REPORTING_ONLY = ("pandas", "matplotlib", "seaborn", "pb_bench.reporting")


def _imported(path: Path) -> set[str]:
    """The modules a file imports, at its top or inside functions."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            names.add(node.module)
    return names


def test_the_runner_imports_no_reporting_module_and_no_pandas():
    assert len(RUNNER) >= 11  # the runner's files are where this test looks for them
    found = {
        path.relative_to(PACKAGE.parent).as_posix(): sorted(
            name for name in _imported(path)
            if any(name == banned or name.startswith(banned + ".") for banned in REPORTING_ONLY)
        )
        for path in RUNNER
    }
    assert {path: names for path, names in found.items() if names} == {}


RUNNER_MODULES = [
    "pb_bench.results",
    *(f"pb_bench.running.{path.stem}" for path in RUNNER if path.parent.name == "running"),
    "pb_bench.commands.cli",
    "pb_bench.commands.train",
    "pb_bench.commands.evaluate",
    "pb_bench.commands.rollout",
]


@pytest.mark.slow
def test_the_runner_and_the_commands_load_without_pandas():
    """Made unimportable, pandas is needed by none of them, while the report's tables do
    need it. (LightGBM imports pandas when it is installed, for its DataFrame inputs,
    and copes without it, so ``'pandas' not in sys.modules`` cannot be asked of a
    process that imports ``agents``.)"""
    script = (
        "import importlib, sys\n"
        "sys.modules['pandas'] = None\n"
        f"for name in {RUNNER_MODULES!r}:\n"
        "    importlib.import_module(name)\n"
        "loaded = sorted(m for m in ('matplotlib', 'seaborn', 'pb_bench.reporting.tables')\n"
        "                if sys.modules.get(m) is not None)\n"
        "print('loaded:', loaded)\n"
        "try:\n"
        "    import pb_bench.reporting.tables\n"
        "except ImportError as error:\n"
        "    print('tables:', error.name)\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == ["loaded: []", "tables: pandas"]
