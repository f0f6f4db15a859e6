"""``pb-bench leaderboard``: run every cell of the paper's figures that has no result yet.

The figures (:mod:`pb_bench.running.experiments`) are expanded into cells under a profile
(``smoke``: tiny budgets, the whole pipeline in minutes; ``paper``: the paper's
budgets). A cell whose result file exists and is valid (:mod:`pb_bench.results`: same
hash, same config) and whose kept policy, if its figure keeps one, loads is skipped (a
truncated or damaged ``.policy.json`` has its cell run again, with a line saying so);
the others run on the executor (:mod:`pb_bench.running.executors`, local processes or Dask)
and each result is written by this process, atomically, as soon as its cell finishes.
So a killed run resumes where it stopped: the cells it finished are kept as they are,
the one it was running is run again, and no partial file is ever read (the temporary
files a killed run leaves are deleted when the next run starts). Cells that are the
same run in several figures are run once (:mod:`pb_bench.running.reuse`). A progress bar shows
the cells done out of the expansion's total and an ETA.

SIGINT (Ctrl-C) and SIGTERM stop the command: its workers are terminated, the cells
finished are kept, and one line says so (status 130 or 143). Its workers also exit by
themselves within a second when the command is killed (:mod:`pb_bench.running.executors`).

One run at a time writes a results directory: the run holds an exclusive lock on
``<results>/.leaderboard.lock`` (released by the system however the run ends).
"""

from __future__ import annotations

import argparse
import contextlib
import fcntl
import os
import signal
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

import agents
from pb_bench.results import (
    DEFAULT_RESULTS_DIR,
    FIGURES,
    PROFILES,
    config_hash,
    existing_result,
    profile_dirs,
    remove_temporary_files,
    write_result,
)
from pb_bench.running.cells import run_cell
from pb_bench.running.executors import EXECUTORS, run_tasks
from pb_bench.running.experiments import Cell, expand
from pb_bench.running.reuse import (
    can_serve,
    derived_result,
    own_result,
    representatives,
    run_identity,
)
from pb_core.checks import check_choice, check_positive_int
from pb_core.files import check_output_directory

LOCK_NAME = ".leaderboard.lock"


@dataclass(frozen=True)
class RunSummary:
    """What a run did: the cells it ran, the cells it took from a run of the same identity
    (:mod:`pb_bench.running.reuse`), skipped (already done) and that failed (with why)."""

    ran: int
    reused: int
    skipped: int
    failed: list[tuple[Cell, str]]


@contextlib.contextmanager
def results_lock(results_dir: Path) -> Iterator[None]:
    """Hold the results directory's lock, or the one-line error that another run holds it."""
    results_dir.mkdir(parents=True, exist_ok=True)
    with open(results_dir / LOCK_NAME, "a") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ValueError(
                f"invalid results directory {str(results_dir)!r}: another pb-bench leaderboard "
                "run is writing it (one run at a time per directory)"
            ) from None
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def kept_policy_problem(results_dir: Path, document: dict) -> str | None:
    """Why the policy file a done cell kept (``policy_file``) cannot be loaded, a truncated
    or damaged copy; None when it loads with ``agents.load_policy`` or the cell keeps none."""
    if "policy_file" not in document:
        return None
    try:
        agents.load_policy(results_dir / document["policy_file"])
    except Exception as error:  # whatever stops it loading, the kept policy is of no use
        detail = str(error).splitlines()[0] if str(error) else type(error).__name__
        return f"its kept policy {document['policy_file']!r} cannot be loaded ({detail})"
    return None


def cell_name(cell: Cell) -> str:
    """``fig4/<hash> (label, env, protocol, seed)``, for messages."""
    config = cell.config
    variant = ", ".join(f"{k}={v}" for k, v in config["variant"].items())
    return (
        f"{config['figure']}/{config_hash(config)} ({config['label']}"
        f"{', ' + variant if variant else ''}, {config['env_id']}, {config['protocol']} "
        f"protocol, seed {config['seed']})"
    )


def run_leaderboard(
    profile: str,
    only: Sequence[str] | None = None,
    workers: int = 1,
    executor: str = "local",
    scheduler: str | None = None,
    results_dir: str | os.PathLike | None = None,
    experiments_dir: str | os.PathLike | None = None,
    progress: bool = True,
) -> RunSummary:
    """Run the cells of ``profile`` (the figures ``only``, default all) that have no result
    under ``results_dir`` (None: the profile's, :func:`pb_bench.results.profile_dirs`).

    An existing ``results_dir`` is resumed (the module docstring); it is checked before
    any cell runs (:func:`pb_core.files.check_output_directory`)."""
    check_choice("executor", executor, EXECUTORS)
    check_positive_int("workers", workers)
    results_dir = check_output_directory(
        profile_dirs(profile)[0] if results_dir is None else results_dir, name="--results"
    )
    cells = expand(profile, only, experiments_dir)
    with results_lock(results_dir):
        remove_temporary_files(results_dir)
        pending: dict[str, Cell] = {}
        done: dict[str, list[dict]] = {}
        for cell in cells:
            document = existing_result(results_dir, cell.config)
            problem = None if document is None else kept_policy_problem(results_dir, document)
            if problem is not None:
                tqdm.write(f"pb-bench leaderboard: cell {cell_name(cell)}: {problem}; running "
                           "the cell again", file=sys.stderr)
                document = None
            if document is None:
                pending.setdefault(config_hash(cell.config), cell)
            else:
                done.setdefault(run_identity(cell.config), []).append(document)
        total = len({config_hash(cell.config) for cell in cells})
        failed: list[tuple[Cell, str]] = []
        reused = 0
        with tqdm(
            total=total, initial=total - len(pending), unit="cell", disable=not progress,
            desc=f"leaderboard {profile}", dynamic_ncols=True, file=sys.stderr,
        ) as bar:
            to_run = []
            for cell in pending.values():
                source = next((d for d in done.get(run_identity(cell.config), [])
                               if can_serve(d, cell)), None)
                if source is None:
                    to_run.append(cell)
                    continue
                policy = None
                if cell.save_policy:
                    policy = (results_dir / source["policy_file"]).read_text(encoding="utf-8")
                write_result(results_dir, *derived_result(cell, source, results_dir, policy))
                reused += 1
                bar.update()
            plan = representatives(to_run)
            runnable = [run for _, run, _ in plan.values()]
            outcomes = run_tasks(
                run_cell, runnable, executor, workers, scheduler,
                keys=[f"pb-bench-cell-{config_hash(run.config)}" for run in runnable],
            )
            with contextlib.closing(outcomes):  # however the loop ends, the workers end
                for run, outcome in outcomes:
                    first, _, others = plan[run_identity(run.config)]
                    if isinstance(outcome, BaseException):
                        message = f"{type(outcome).__name__}: {outcome}".splitlines()[0]
                        for cell in (first, *others):
                            failed.append((cell, message))
                            bar.write(f"pb-bench leaderboard: cell {cell_name(cell)} failed: "
                                      f"{message}", file=sys.stderr)
                            bar.update()
                        continue
                    write_result(results_dir, *own_result(first, outcome.document,
                                                          outcome.policy))
                    bar.update()
                    for cell in others:
                        write_result(results_dir, *derived_result(
                            cell, outcome.document, results_dir, outcome.policy))
                        reused += 1
                        bar.update()
    return RunSummary(len(pending) - len(failed) - reused, reused, total - len(pending), failed)


def default_workers() -> int:
    """The CPUs this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--profile", required=True, choices=PROFILES,
                        help="smoke: tiny budgets, minutes; paper: the paper's budgets")
    parser.add_argument("--only", nargs="+", metavar="FIGURE",
                        help=f"run these figures only (shipped: {', '.join(FIGURES)}; with "
                        "--experiments, that directory's)")
    parser.add_argument("--workers", type=int, default=default_workers(), metavar="N",
                        help="worker processes (default: the CPUs available, %(default)s here)")
    parser.add_argument("--executor", choices=EXECUTORS, default="local",
                        help="local: worker processes on this machine; dask: a Dask cluster "
                        "(default: %(default)s)")
    parser.add_argument("--scheduler", metavar="tcp://host:port",
                        help="a Dask scheduler to run on (with --executor dask)")
    parser.add_argument("--results", type=Path, metavar="DIR",
                        help=f"where the result files go (default {DEFAULT_RESULTS_DIR} for "
                        "the paper profile, leaderboard/<profile>/results for the others); an "
                        "existing directory is resumed: its valid results are kept")
    parser.add_argument("--experiments", type=Path, metavar="DIR",
                        help="a directory of your own figures (*.toml; leaderboard.toml "
                        "optional) to run instead of the shipped ones")


class Stopped(BaseException):
    """SIGINT or SIGTERM ended the run (:func:`stopping_on_signals`). A BaseException, as
    KeyboardInterrupt is, so that no ``except Exception`` on the way takes it for a cell's
    error."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def stopping_on_signals() -> Iterator[None]:
    """Meanwhile, SIGINT and SIGTERM raise :class:`Stopped` in the main thread, which ends
    the run as an exception does (the workers terminated, the lock released, no partial
    file); the first one only: the others are ignored while the run ends. The handlers
    before are restored after."""

    def stop(signum: int, frame: object) -> None:
        for name in STOP_SIGNALS:
            signal.signal(name, signal.SIG_IGN)
        raise Stopped(signum)

    previous = {name: signal.signal(name, stop) for name in STOP_SIGNALS}
    try:
        yield
    finally:
        for name, handler in previous.items():
            signal.signal(name, handler)


def run_from_args(args: argparse.Namespace, prog: str = "pb-bench leaderboard") -> int:
    """The command: its summary line, and its status: 0, 1 if a cell failed, 2 for bad
    arguments, 128 + the signal's number when SIGINT (130) or SIGTERM (143) stopped it,
    with one line saying where the finished cells are."""
    if args.scheduler is not None and args.executor != "dask":
        print(f"{prog}: error: --scheduler needs --executor dask", file=sys.stderr)
        return 2
    results = args.results or profile_dirs(args.profile)[0]
    with stopping_on_signals():
        try:
            summary = run_leaderboard(
                args.profile, args.only, args.workers, args.executor, args.scheduler,
                args.results, args.experiments,
            )
        except ValueError as error:
            print(f"{prog}: error: {error}", file=sys.stderr)
            return 2
        except Stopped as stopped:
            print(f"{prog}: stopped by {signal.Signals(stopped.signum).name}: the cells that "
                  f"finished are kept in {results} (run the same command again to resume)",
                  file=sys.stderr)
            return 128 + stopped.signum
    print(
        f"{args.profile} profile: {summary.ran} cells run, {summary.reused} taken from the same "
        f"run in another figure, {summary.skipped} already done, "
        f"{len(summary.failed)} failed; results in {results}"
    )
    return 1 if summary.failed else 0
