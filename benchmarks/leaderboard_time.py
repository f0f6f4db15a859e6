"""The paper profile's cost per figure, against the goal of the whole profile in under 3
hours on this machine (2 cores).

Reads the committed result files (``leaderboard/results``) of the paper profile's current
cells: each records its ``wall_time``, the seconds of one worker process. A cell not run
yet costs nothing when it is the same run as a cell done or counted before it (``shared``,
:mod:`pb_bench.running.reuse`; a done cell copied from such a run costs nothing either); the
others are estimated from the cells done that share its learner, named configuration, env,
protocol and grid value; failing that, its learner, configuration, env and protocol (a
grid cell from the same learner's Figure 4 row: the estimate says so); cells with no such
peer are counted as unknown. The wall time on ``--workers`` processes is the CPU time over
the workers, a lower bound (the last cells run alone).

    python benchmarks/leaderboard_time.py [--workers 2] [--results leaderboard/results]
"""

from __future__ import annotations

import argparse
from collections import defaultdict
from collections.abc import Mapping
from typing import Any

from pb_bench.results import DEFAULT_RESULTS_DIR, FIGURES, collect, config_hash
from pb_bench.running.experiments import expand
from pb_bench.running.reuse import run_identity

GOAL_HOURS = 3.0


def _keys(config: Mapping[str, Any]) -> tuple[tuple, tuple]:
    """The exact peer key (with the grid value) and the row key (without it)."""
    row = (config["learner"], config["config"], config["controller"], config["env_id"],
           config["protocol"], config["demonstrations"])
    return (*row, tuple(sorted(config["variant"].items()))), row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--results", default=str(DEFAULT_RESULTS_DIR))
    args = parser.parse_args()

    cells = expand("paper")
    needs_expected = {config_hash(c.config) for c in cells if c.expected_reward}
    collection = collect(args.results, cells)
    exact, by_row = defaultdict(list), defaultdict(list)
    # the runs done or already counted (pb_bench.running.reuse), by identity and by whether they
    # hold Figure 5's expected reward (a cell that keeps it needs a source that has it)
    runs = set()
    for document in collection.results:
        identity = run_identity(document["config"])
        runs.add((identity, False))
        if document["expected_reward"] is not None:
            runs.add((identity, True))
        if "reused_from" in document:
            continue
        key, row = _keys(document["config"])
        exact[key].append(document["wall_time"])
        by_row[row].append(document["wall_time"])

    table: dict[str, dict[str, float]] = {
        figure: defaultdict(float) for figure in FIGURES
    }
    for document in collection.results:
        line = table[document["config"]["figure"]]
        line["cells"] += 1
        line["done"] += 1
        if "reused_from" not in document:
            line["done_seconds"] += document["wall_time"]
    for config in collection.missing:
        line = table[config["figure"]]
        line["cells"] += 1
        run = (run_identity(config), config_hash(config) in needs_expected)
        if run in runs:
            line["shared"] += 1
            continue
        runs.update({run, (run[0], False)})
        key, row = _keys(config)
        if exact.get(key):
            line["estimated_seconds"] += sum(exact[key]) / len(exact[key])
        elif by_row.get(row):
            line["estimated_seconds"] += sum(by_row[row]) / len(by_row[row])
            line["from_row"] += 1
        else:
            line["unknown"] += 1

    header = (f"{'figure':<7} {'cells':>6} {'done':>6} {'CPU h done':>11} {'CPU h rest':>11} "
              f"{'shared':>7} {'(row est.)':>10} {'unknown':>8} {f'wall h on {args.workers}':>12}")
    print(header)
    print("-" * len(header))
    totals = defaultdict(float)
    for figure in FIGURES:
        line = table[figure]
        for name, value in line.items():
            totals[name] += value
        _print_line(figure, line, args.workers)
    print("-" * len(header))
    _print_line("all", totals, args.workers)
    wall = (totals["done_seconds"] + totals["estimated_seconds"]) / args.workers / 3600
    unknown = f" and {int(totals['unknown'])} cells of unknown cost" if totals["unknown"] else ""
    print(f"\nthe whole profile: {wall:.2f} h on {args.workers} workers{unknown}, "
          f"{wall / GOAL_HOURS:.2f}x the goal of {GOAL_HOURS:.0f} h "
          f"({'met' if wall <= GOAL_HOURS and not unknown else 'not met'})")


def _print_line(name: str, line: Mapping[str, float], workers: int) -> None:
    done, rest = line.get("done_seconds", 0.0) / 3600, line.get("estimated_seconds", 0.0) / 3600
    print(f"{name:<7} {int(line.get('cells', 0)):>6} {int(line.get('done', 0)):>6} "
          f"{done:>11.2f} {rest:>11.2f} {int(line.get('shared', 0)):>7} "
          f"{int(line.get('from_row', 0)):>10} "
          f"{int(line.get('unknown', 0)):>8} {(done + rest) / workers:>12.2f}")


if __name__ == "__main__":
    main()
