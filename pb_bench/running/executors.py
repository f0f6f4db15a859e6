"""Where the leaderboard's cells run: local worker processes, or a Dask cluster.

:func:`run_tasks` calls ``function(item)`` for every item on ``workers`` workers and
yields ``(item, result)`` as each finishes, ``result`` being the exception for a call
that raised (the other calls go on). The results come back to the calling process,
which alone writes files, so a cluster needs no shared file system.

- ``"local"`` (default): a :class:`concurrent.futures.ProcessPoolExecutor` of
  ``workers`` processes started with ``spawn`` (a fresh interpreter, no state copied from
  the parent), each single-threaded: ``OMP_NUM_THREADS=1`` is in their environment (set
  in the parent's environment while the pool runs, since the BLAS reads it when numpy is
  imported, before any initializer could run), and LightGBM gets ``num_threads``
  explicitly from the learners. The workers never outlive the run:

  - the iterator ended early (closed, or an exception in the caller, Ctrl-C's
    KeyboardInterrupt included) terminates them (SIGTERM) instead of waiting for their
    cells;
  - they start with SIGINT blocked (the mask of the thread that spawns them, inherited
    through exec), so Ctrl-C, which the terminal sends to the whole process group,
    reaches the parent alone, which ends them, and no worker prints a traceback;
  - a worker whose parent dies without ending it (SIGKILL, a crash) exits within
    :data:`PARENT_POLL_SECONDS`: a watchdog thread started by the pool's initializer
    polls ``os.getppid()`` against the parent's pid, which the initializer is given (so
    a parent that died before the worker started is seen too). The resource tracker
    then exits by itself, once every process holding its pipe is gone. Polling was
    chosen over Linux's ``prctl(PR_SET_PDEATHSIG)``: that signal is sent when the
    *thread* that spawned the worker exits, not the process (a pool driven from a
    short-lived thread would lose its workers early), it needs ctypes and exists on
    Linux only, while ``getppid`` changes on every POSIX system when the parent dies.
- ``"dask"``: Dask's ``distributed``: a :class:`distributed.LocalCluster` of ``workers``
  single-threaded worker processes listening on loopback (127.0.0.1) only, or, given
  ``scheduler`` (``tcp://host:port``), the cluster of that scheduler, whose workers must
  have this package installed (Dask's nannies start workers with
  ``OMP_NUM_THREADS=1``, its ``distributed.nanny.pre-spawn-environ`` default). Each
  task is submitted with ``retries`` (a task that raised is run again that many times)
  and the scheduler reschedules the tasks of a worker that died.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any

from pb_core.checks import check_choice, check_positive_int

EXECUTORS = ("local", "dask")
PARENT_POLL_SECONDS = 0.5
"""How often a local worker checks that its parent is alive."""
DASK_RETRIES = 2
"""How many times a Dask task that failed (its worker lost, or an error) is run again."""


@contextlib.contextmanager
def single_threaded_children() -> Iterator[None]:
    """``OMP_NUM_THREADS=1`` in the environment that child processes inherit, meanwhile."""
    before = os.environ.get("OMP_NUM_THREADS")
    os.environ["OMP_NUM_THREADS"] = "1"
    try:
        yield
    finally:
        if before is None:
            del os.environ["OMP_NUM_THREADS"]
        else:
            os.environ["OMP_NUM_THREADS"] = before


def _watch_parent(parent: int) -> None:
    """Exit the moment ``os.getppid()`` is no longer ``parent``: the parent died."""
    while os.getppid() == parent:
        time.sleep(PARENT_POLL_SECONDS)
    os._exit(1)


def start_worker(parent: int) -> None:
    """The initializer of every local worker: the watchdog of its parent ``parent``
    (module docstring), a daemon thread, so it never keeps a worker alive."""
    threading.Thread(target=_watch_parent, args=(parent,), name="pb-bench-parent-watch",
                     daemon=True).start()


@contextlib.contextmanager
def sigint_blocked() -> Iterator[None]:
    """SIGINT blocked in this thread meanwhile (a SIGINT that comes is delivered after), so
    the processes it spawns start with SIGINT blocked."""
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _terminate_workers(pool: ProcessPoolExecutor) -> None:
    # The pool's own table of its processes: Python 3.11 has no public way to end them.
    for process in list((pool._processes or {}).values()):
        process.terminate()


def _local(function: Callable, items: Sequence[Any], workers: int) -> Iterator[tuple[Any, Any]]:
    if not items:
        return
    context = multiprocessing.get_context("spawn")
    with single_threaded_children(), ProcessPoolExecutor(
        workers, mp_context=context, initializer=start_worker, initargs=(os.getpid(),)
    ) as pool:
        try:
            with sigint_blocked():  # the workers are spawned by submit
                futures = {pool.submit(function, item): item for item in items}
            for future in as_completed(futures):
                error = future.exception()
                yield futures[future], future.result() if error is None else error
        except BaseException:  # closed early, or interrupted: the cells left are not wanted
            _terminate_workers(pool)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def _dask(
    function: Callable, items: Sequence[Any], workers: int, scheduler: str | None,
    keys: Sequence[str],
) -> Iterator[tuple[Any, Any]]:
    if not items:
        return
    try:
        import distributed
    except ImportError:
        raise ValueError(
            "invalid executor 'dask': Dask's distributed is not installed (pip install "
            "'policyboost-bench[dask]')"
        ) from None
    with contextlib.ExitStack() as stack:
        stack.enter_context(single_threaded_children())
        if scheduler is None:
            cluster = stack.enter_context(distributed.LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                dashboard_address=None, silence_logs=logging.ERROR,
            ))
            client = stack.enter_context(distributed.Client(cluster))
        else:
            try:
                client = stack.enter_context(distributed.Client(scheduler, timeout=30))
            except (OSError, TimeoutError, ValueError) as error:
                raise ValueError(
                    f"invalid scheduler {scheduler!r}: cannot connect ({error})"
                ) from None
        futures = {
            client.submit(function, item, key=key, pure=False, retries=DASK_RETRIES): item
            for item, key in zip(items, keys, strict=True)
        }
        try:
            for future in distributed.as_completed(futures):
                try:
                    result = future.result()
                except Exception as error:
                    result = error
                yield futures[future], result
        finally:
            client.cancel(list(futures))


def run_tasks(
    function: Callable,
    items: Sequence[Any],
    executor: str = "local",
    workers: int = 1,
    scheduler: str | None = None,
    keys: Sequence[str] | None = None,
) -> Iterator[tuple[Any, Any]]:
    """``(item, function(item) or its exception)`` as each finishes (module docstring);
    ``keys`` name the Dask tasks (unique; default: their positions). A generator: close it
    (``contextlib.closing``) when leaving it before its end, which ends the workers."""
    check_choice("executor", executor, EXECUTORS)
    workers = check_positive_int("workers", workers)
    if scheduler is not None and executor != "dask":
        raise ValueError(f"invalid scheduler {scheduler!r}: a scheduler needs --executor dask")
    if executor == "local":
        return _local(function, items, workers)
    keys = [f"task-{k}" for k in range(len(items))] if keys is None else list(keys)
    return _dask(function, items, workers, scheduler, keys)
