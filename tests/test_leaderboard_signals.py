"""``pb-bench leaderboard`` ended by a signal leaves no process behind (issue 22, part 3.1):
SIGTERM and Ctrl-C end its workers and exit with one line; after a SIGKILL of the run,
its workers notice that their parent is gone and exit. Real runs in subprocesses, whose
processes are read from /proc."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from leaderboard_helpers import copy_experiments, edit

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not Path("/proc/self/stat").is_file(), reason="reads /proc"),
]

GONE_WITHIN = 5.0
"""Seconds the workers may take to exit once their run is ended."""


def _stat(pid: int) -> tuple[str, int] | None:
    """(state, parent pid) of a process, or None once it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return None
    fields = text[text.rindex(")") + 2:].split()
    return fields[0], int(fields[1])


def _alive(pid: int) -> bool:
    stat = _stat(pid)
    return stat is not None and stat[0] != "Z"  # a zombie holds no memory, only its exit code


def _children(pid: int) -> dict[int, str]:
    """The processes whose parent is ``pid``: their command lines."""
    found = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and (stat := _stat(int(entry.name))) and stat[1] == pid:
            try:
                found[int(entry.name)] = (entry / "cmdline").read_bytes().replace(b"\0", b" ")\
                    .decode(errors="replace")
            except (FileNotFoundError, ProcessLookupError):
                continue
    return found


def _has_loaded_lightgbm(pid: int) -> bool:
    try:
        return "lib_lightgbm" in Path(f"/proc/{pid}/maps").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return False


def _start(tmp_path: Path) -> tuple[subprocess.Popen, dict[int, str]]:
    """A leaderboard run of Figure 5's three cells, made long (200 iterations), on two
    workers; once both workers and the resource tracker are there, both workers have
    imported the learners (LightGBM's library is mapped) and two more seconds have gone
    by (the workers are in their cells), the run and its child processes."""
    folder = copy_experiments(tmp_path)
    edit(folder / "fig5.toml", "seeds = 1\niterations = 2", "seeds = 1\niterations = 200")
    process = subprocess.Popen(
        [sys.executable, "-m", "pb_bench.commands.cli", "leaderboard", "--profile", "smoke",
         "--only", "fig5", "--workers", "2", "--results", str(tmp_path / "results"),
         "--experiments", str(folder)],
        start_new_session=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    deadline = time.monotonic() + 120
    while True:
        children = _children(process.pid)
        workers = [pid for pid, line in children.items() if "spawn_main" in line]
        if (len(workers) == 2 and all(map(_has_loaded_lightgbm, workers))
                and any("resource_tracker" in line for line in children.values())):
            break
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "no two workers running cells after 120 s"
        time.sleep(0.1)
    time.sleep(2.0)
    return process, children


def _assert_gone(pids: dict[int, str]) -> None:
    deadline = time.monotonic() + GONE_WITHIN
    while any(_alive(pid) for pid in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert {pid: line for pid, line in pids.items() if _alive(pid)} == {}


@pytest.mark.parametrize(
    ("name", "send", "status"),
    [
        ("SIGTERM", lambda process: process.send_signal(signal.SIGTERM), 128 + signal.SIGTERM),
        # Ctrl-C: the terminal sends SIGINT to the whole foreground process group.
        ("SIGINT", lambda process: os.killpg(process.pid, signal.SIGINT), 128 + signal.SIGINT),
    ],
)
def test_a_signal_ends_the_workers_and_the_run_with_one_line(tmp_path, name, send, status):
    process, children = _start(tmp_path)
    try:
        send(process)
        _, err = process.communicate(timeout=30)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
        for pid in children:
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
    assert process.returncode == status, err
    assert "Traceback" not in err, err
    last = err.strip().splitlines()[-1]
    assert last == (
        f"pb-bench leaderboard: stopped by {name}: the cells that finished are kept in "
        f"{tmp_path / 'results'} (run the same command again to resume)"
    )
    _assert_gone(children)


def test_the_workers_of_a_killed_run_exit_by_themselves(tmp_path):
    process, children = _start(tmp_path)
    try:
        process.kill()  # the run alone: its workers are left without their parent
        process.wait(timeout=30)
        _assert_gone(children)
    finally:
        for pid in children:
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
