"""Result files (pb_bench.results), Figure 5's normalised expected reward
(pb_bench.running.expected_reward) and the runner's lock, on cells that take milliseconds."""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest

from pb_bench.results import (
    ResultFileError,
    collect,
    config_hash,
    existing_result,
    read_result,
    remove_temporary_files,
    result_path,
    write_result,
)
from pb_bench.running.cells import run_cell
from pb_bench.running.expected_reward import normalised_expected_reward
from pb_bench.running.experiments import Cell, expand
from pb_bench.running.leaderboard import results_lock, run_leaderboard
from pb_core.trajectory import Trajectory


@pytest.fixture(scope="module")
def reference_cells():
    """fig4's reference rows under the smoke profile (controllers and optima)."""
    return [c for c in expand("smoke", ["fig4"]) if c.config["kind"] != "learner"]


def _steps(probability: float, n: int, goal: bool = True) -> Trajectory:
    return Trajectory(
        states=np.zeros((n, 1)), actions=np.zeros(n, dtype=np.int64),
        behaviour_probs=np.full(n, probability), rewards=np.full(n, -1.0),
        terminated=goal, truncated=not goal, goal_reached=goal, horizon=2000,
    )


def test_expected_reward_by_hand():
    a, b = _steps(0.5, 2), _steps(0.5, 1)  # p = 0.25 and 0.5
    # R(τ) of a goal reached in n steps of -1 is -1 per step over the whole horizon: -1
    assert a.trajectory_reward == b.trajectory_reward == -1.0
    c = _steps(0.5, 3, goal=False)  # p = 0.125, R = -3/2000
    value = normalised_expected_reward([a, b, c])
    assert value == pytest.approx((-1.0 * 0.25 - 1.0 * 0.5 - 3 / 2000 * 0.125) / 0.875, rel=1e-12)


def test_expected_reward_in_log_space():
    # p(τ) = 2^-2000 and 4^-2000 underflow to 0 as products; their ratio is 2^2000.
    likely, unlikely = _steps(0.5, 2000, goal=False), _steps(0.25, 2000, goal=True)
    assert np.prod(likely.behaviour_probs) == 0.0
    assert normalised_expected_reward([likely, unlikely]) == likely.trajectory_reward
    even = normalised_expected_reward([_steps(0.5, 2000, goal=False), _steps(0.5, 2000)])
    assert even == pytest.approx((-1.0 - 1.0) / 2)
    with pytest.raises(ValueError, match="probability 0"):
        normalised_expected_reward([_steps(0.0, 3)])


@pytest.mark.slow
def test_expected_reward_leaves_training_unchanged():
    cell = expand("smoke", ["fig5"])[0]
    assert cell.expected_reward
    recorded = run_cell(cell).document
    plain = run_cell(Cell(cell.config)).document
    timing = {"wall_time", "time_sampling", "time_labels", "time_fit"}
    strip = [[{k: v for k, v in r.items() if k not in timing} for r in d["history"]]
             for d in (recorded, plain)]
    assert strip[0] == strip[1]
    assert recorded["evaluations"] == plain["evaluations"]
    assert plain["expected_reward"] is None
    assert len(recorded["expected_reward"]) == 2
    # Mountain Car's R(τ) is the average reward over the horizon, in [-1, 0]
    assert all(-1.0 <= v <= 0.0 for v in recorded["expected_reward"])


def test_written_results_read_back_with_the_umask_mode(tmp_path, reference_cells):
    cell = reference_cells[0]
    document = run_cell(cell).document
    previous = os.umask(0o027)
    try:
        path = write_result(tmp_path, document, policy='{"not": "checked here"}')
    finally:
        os.umask(previous)
    assert path == tmp_path / "fig4" / f"{config_hash(cell.config)}.json"
    assert path.stat().st_mode & 0o777 == 0o640
    policy = tmp_path / "fig4" / f"{config_hash(cell.config)}.policy.json"
    assert policy.stat().st_mode & 0o777 == 0o640
    read = existing_result(tmp_path, cell.config)
    assert read["policy_file"] == f"fig4/{policy.name}"
    assert {k: v for k, v in read.items() if k != "policy_file"} == document
    assert existing_result(tmp_path, reference_cells[1].config) is None


def test_optimum_and_controller_documents(reference_cells):
    from pb_envs.reference import optimal_steps

    for cell in reference_cells:
        document = run_cell(cell).document
        (entry,) = document["evaluations"]
        assert entry["iteration"] == 0 and document["history"] == []
        assert document["metric"] == "steps_to_goal" and document["higher_is_better"] is False
        if cell.config["kind"] == "optimum":
            reference = optimal_steps(cell.config["env_id"])
            assert entry["greedy"]["mean"] == pytest.approx(reference["mean"], rel=1e-12)
            assert len(entry["greedy"]["per_episode"]) == 200 and entry["stochastic"] is None
        else:
            assert entry["stochastic"] == entry["greedy"]
            assert len(entry["greedy"]["per_episode"]) == 3


@pytest.mark.parametrize(
    ("damage", "expected"),
    [
        (lambda text: text[: len(text) // 2], "not readable JSON"),
        (lambda text: text.replace('"format_version": 1', '"format_version": 2'),
         "field 'format_version' is 2"),
        (lambda text: text.replace('"env_steps": 0', '"env_steps": -1'), "field 'env_steps'"),
        (lambda text: text.replace('"label": "Random"', '"label": "Chance"'), "field 'hash'"),
        (lambda text: text.replace('"env_steps": 0', '"reused_from": "fig4/elsewhere.json",'
                                   ' "env_steps": 0'),
         "field 'reused_from' is 'fig4/elsewhere.json', expected another result file's name"),
    ],
)
def test_invalid_result_files_are_one_clear_line(tmp_path, reference_cells, damage, expected):
    cell = reference_cells[0]
    assert cell.config["label"] == "Random"
    path = write_result(tmp_path, run_cell(cell).document)
    path.write_text(damage(json.dumps(json.loads(path.read_text()), indent=1)))
    for read in (lambda: existing_result(tmp_path, cell.config), lambda: read_result(path)):
        with pytest.raises(ResultFileError) as error:
            read()
        assert "\n" not in str(error.value)
        assert str(path) in str(error.value) and expected in str(error.value)
    # the runner stops on it, naming the file, rather than running over it
    with pytest.raises(ResultFileError, match=str(path)):
        run_leaderboard("smoke", ["fig4"], results_dir=tmp_path, progress=False)


def test_temporary_files_are_removed_and_stale_results_ignored(tmp_path, reference_cells):
    cells = reference_cells[:3]
    for cell in cells[:2]:
        write_result(tmp_path, run_cell(cell).document)
    leftover = tmp_path / "fig4" / ".0123456789abcdef.json.x1y2.tmp"
    leftover.write_text('{"half": ')
    changed = {**cells[2].config, "label": "Random (old label)"}
    write_result(tmp_path, run_cell(Cell(changed)).document)  # a result of an old config
    assert remove_temporary_files(tmp_path) == [leftover]
    assert not leftover.exists()
    collection = collect(tmp_path, cells)
    assert [d["config"] for d in collection.results] == [c.config for c in cells[:2]]
    assert collection.missing == [cells[2].config]
    assert collection.ignored == [result_path(tmp_path, changed)]


def test_one_run_at_a_time_per_results_directory(tmp_path):
    with results_lock(tmp_path), pytest.raises(ValueError, match="another pb-bench leaderboard"):
        run_leaderboard("smoke", ["fig5"], results_dir=tmp_path, progress=False)
    assert not any(p.is_dir() for p in tmp_path.iterdir())


def test_wall_time_and_provenance(reference_cells):
    document = run_cell(reference_cells[0]).document
    assert document["package_version"] == "0.1.0"
    commit = document["git_commit"]
    assert commit is None or (len(commit) == 40 and int(commit, 16) >= 0)
    assert math.isfinite(document["wall_time"]) and document["wall_time"] >= 0
