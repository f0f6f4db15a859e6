"""The leaderboard end to end: the smoke profile of every figure on local worker processes,
a SIGKILLed run resumed, a changed parameter, the Dask executor, reproducibility, and the
train / evaluate commands scored against the cells they reproduce."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import distributed
import pytest
from leaderboard_helpers import copy_experiments, edit

import agents
from pb_bench.commands.cli import main
from pb_bench.results import collect, config_hash, read_result, result_path
from pb_bench.running.cells import run_cell
from pb_bench.running.evaluation import evaluate, learner_policy
from pb_bench.running.executors import run_tasks
from pb_bench.running.experiments import expand
from pb_bench.running.leaderboard import cell_name, run_leaderboard
from pb_bench.running.reuse import run_identity

CORRIDOR = "CorridorWorld-PB-v0"
TIMING = {"wall_time", "time_sampling", "time_labels", "time_fit"}
RESULT = re.compile(r"^[0-9a-f]{16}\.json$")


def numbers(document):
    """A result's numbers: everything but the clock's fields, the git commit (a run from
    the checkout finds it, one of the installed package does not) and ``reused_from`` (a
    cell run alone and the same cell copied from another figure's run are the same)."""
    history = [{k: v for k, v in r.items() if k not in TIMING} for r in document["history"]]
    kept = {k: v for k, v in document.items()
            if k not in ("wall_time", "git_commit", "reused_from")}
    return {**kept, "history": history}


def result_files(folder: Path) -> dict[str, bytes]:
    if not folder.is_dir():
        return {}
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if RESULT.match(p.name)}


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    """The whole smoke profile, run once on 2 local worker processes."""
    results = tmp_path_factory.mktemp("smoke") / "results"
    summary = run_leaderboard("smoke", workers=2, results_dir=results, progress=False)
    return results, summary


@pytest.mark.integration
def test_the_smoke_profile_runs_every_figure_into_valid_files(smoke):
    results, summary = smoke
    cells = expand("smoke")
    assert summary.failed == []
    runs = {run_identity(c.config) for c in cells}
    assert (summary.ran, summary.reused, summary.skipped) == (
        len(runs), len(cells) - len(runs), 0)
    expected = {(c.config["figure"], f"{config_hash(c.config)}.json") for c in cells}
    found = {(p.parent.name, p.name) for p in results.glob("*/*.json") if RESULT.match(p.name)}
    assert found == expected
    mode = 0o666 & ~_umask()
    for cell in cells:
        path = result_path(results, cell.config)
        document = read_result(path)
        assert path.stat().st_mode & 0o777 == mode
        config = cell.config
        assert document["config"] == config
        if config["kind"] == "learner":
            assert [r["iteration"] for r in document["history"]] == [1, 2]
            assert [e["iteration"] for e in document["evaluations"]] == [1, 2]
            for entry in document["evaluations"]:
                assert len(entry["greedy"]["per_episode"]) == len(
                    entry["stochastic"]["per_episode"]) == 3
            assert document["env_steps"] == document["history"][-1]["env_steps"] > 0
        assert (document["expected_reward"] is not None) == (config["figure"] == "fig5"
                                                              and config["kind"] == "learner")
        assert ("policy_file" in document) == cell.save_policy
    metrics = {read_result(result_path(results, c.config))["metric"] for c in cells
               if c.config["figure"] in ("fig6", "fig7")}
    assert metrics == {"hovering_steps", "game_score"}
    assert not list(results.rglob("*.tmp"))



@pytest.mark.integration
def test_a_run_shared_by_figures_is_run_once_and_is_what_running_it_gives(smoke):
    results, _ = smoke
    reused = [c for c in expand("smoke")
              if "reused_from" in read_result(result_path(results, c.config))]
    assert reused  # the smoke profile's fig1-3 defaults are fig4's PolicyBoost (default) runs
    for cell in reused:
        document = read_result(result_path(results, cell.config))
        source = read_result(results / document["reused_from"])
        assert "reused_from" not in source
        assert run_identity(source["config"]) == run_identity(cell.config)
        assert source["config"]["figure"] != cell.config["figure"]
        assert (document["history"], document["evaluations"]) == (
            source["history"], source["evaluations"])
        assert document["hash"] == config_hash(cell.config) != source["hash"]
    # the report counts them per figure
    from pb_bench.reporting.report import write_report

    markdown = write_report(results, results.parent / "report").markdown.read_text()
    for figure in ("fig1", "fig4"):
        copied = sum(c.config["figure"] == figure for c in reused)
        line = next(line for line in markdown.splitlines() if line.startswith(f"| {figure} |"))
        assert line.split(" | ")[3] == str(copied)
    # the copy is what the cell would have computed: run one of them afresh
    cell = reused[0]
    fresh = run_cell(cell).document
    assert "reused_from" not in fresh
    assert numbers(fresh) == numbers(read_result(result_path(results, cell.config)))


@pytest.mark.integration
def test_a_saved_policy_is_the_cells_final_policy(smoke):
    results, _ = smoke
    cell = next(c for c in expand("smoke", ["fig4"]) if c.save_policy
                and c.config["env_id"] == CORRIDOR and c.config["label"] == "NPPG (tuned)")
    document = read_result(result_path(results, cell.config))
    # The kept file is the final learner's policy file: its learner and family are the
    # cell's (the hyperparameters stay in the result's config).
    policy = agents.load_policy(results / document["policy_file"])
    params = cell.config["params"]
    assert policy.learner == cell.config["learner"] == "nppg"
    assert (policy.family.epsilon, policy.family.sampling) == (
        params["epsilon"], params["sampling"])
    evaluation = cell.config["evaluation"]
    again = evaluate(CORRIDOR, {}, evaluation["episodes"], evaluation["seed"],
                     learner_policy(policy))
    final = document["evaluations"][-1]
    assert again == {"greedy": final["greedy"], "stochastic": final["stochastic"]}


@pytest.mark.integration
def test_a_rerun_skips_every_cell_and_changes_nothing(smoke):
    results, _ = smoke
    before = {p: p.read_bytes() for p in results.rglob("*.json")}
    summary = run_leaderboard("smoke", workers=2, results_dir=results, progress=False)
    assert (summary.ran, summary.skipped, summary.failed) == (0, len(expand("smoke")), [])
    assert {p: p.read_bytes() for p in results.rglob("*.json")} == before


@pytest.mark.integration
def test_a_killed_run_resumes_into_a_clean_runs_files(smoke, tmp_path):
    results = tmp_path / "results"
    process = subprocess.Popen(
        [sys.executable, "-m", "pb_bench.commands.cli", "leaderboard", "--profile", "smoke",
         "--only", "fig5", "--workers", "1", "--results", str(results)],
        start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 120
        while not result_files(results / "fig5"):
            assert process.poll() is None, "the run ended before it wrote a result"
            assert time.monotonic() < deadline
            time.sleep(0.01)
        os.killpg(process.pid, signal.SIGKILL)  # the run and its worker, mid-cell
    finally:
        process.wait()
    kept = result_files(results / "fig5")
    assert 1 <= len(kept) < 3
    summary = run_leaderboard("smoke", ["fig5"], workers=1, results_dir=results, progress=False)
    assert (summary.skipped, summary.ran, summary.failed) == (len(kept), 3 - len(kept), [])
    after = result_files(results / "fig5")
    assert {name: after[name] for name in kept} == kept
    assert not list(results.rglob("*.tmp"))
    clean = smoke[0] / "fig5"
    assert set(after) == set(result_files(clean))
    for name in after:
        assert numbers(read_result(results / "fig5" / name)) == numbers(read_result(clean / name))


@pytest.mark.integration
def test_a_resumed_run_runs_again_a_cell_whose_kept_policy_is_truncated(smoke, tmp_path, capsys):
    results = tmp_path / "results"
    shutil.copytree(smoke[0] / "fig4", results / "fig4")
    cell = next(c for c in expand("smoke", ["fig4"]) if c.save_policy
                and c.config["env_id"] == CORRIDOR and c.config["label"] == "NPPG (tuned)")
    policy = results / read_result(result_path(results, cell.config))["policy_file"]
    whole = policy.read_bytes()
    policy.write_bytes(whole[: len(whole) // 2])
    before = result_files(results / "fig4")
    summary = run_leaderboard("smoke", ["fig4"], workers=1, results_dir=results, progress=False)
    assert (summary.ran, summary.skipped, summary.failed) == (1, len(before) - 1, [])
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith(f"pb-bench leaderboard: cell {cell_name(cell)}: its kept policy "
                           f"'fig4/{policy.name}' cannot be loaded (invalid policy file ")
    assert line.endswith("; running the cell again")
    assert policy.read_bytes() == whole
    after = result_files(results / "fig4")
    name = result_path(results, cell.config).name
    assert {k: v for k, v in after.items() if k != name} == {
        k: v for k, v in before.items() if k != name}
    assert numbers(read_result(results / "fig4" / name)) == numbers(
        read_result(smoke[0] / "fig4" / name))


@pytest.mark.integration
def test_changing_one_parameter_recomputes_exactly_that_cell(smoke, tmp_path):
    results = tmp_path / "results"
    shutil.copytree(smoke[0] / "fig5", results / "fig5")
    before = result_files(results / "fig5")
    folder = copy_experiments(tmp_path)
    edit(folder / "fig5.toml", 'label = "NPPG (tuned)"\nlearner = "nppg"\nconfig = "tuned"',
         'label = "NPPG (tuned)"\nlearner = "nppg"\nconfig = "tuned"\nparams = { epsilon = 0.3 }')
    summary = run_leaderboard("smoke", ["fig5"], workers=1, results_dir=results,
                              experiments_dir=folder, progress=False)
    assert (summary.ran, summary.skipped, summary.failed) == (1, 2, [])
    after = result_files(results / "fig5")
    assert {name: after[name] for name in before} == before  # nothing overwritten
    (new,) = set(after) - set(before)
    document = read_result(results / "fig5" / new)
    assert document["config"]["learner"] == "nppg"
    assert document["config"]["params"]["epsilon"] == 0.3
    collection = collect(results, expand("smoke", ["fig5"], folder))
    assert len(collection.results) == 3 and collection.missing == []
    (stale,) = collection.ignored
    assert read_result(stale)["config"]["params"]["epsilon"] == 0.2  # the old NPPG cell


@pytest.mark.integration
def test_a_failing_cell_is_reported_and_the_others_complete(tmp_path, capsys):
    folder = copy_experiments(tmp_path)
    edit(folder / "fig6.toml", "[[controllers]]",
         '[[learners]]\nlabel = "LSPI"\nlearner = "lspi"\nenvs = ["HelicopterHover-PB-v0"]\n\n'
         "[[controllers]]")
    results = tmp_path / "results"
    status = main(["leaderboard", "--profile", "smoke", "--only", "fig6", "--workers", "1",
                   "--results", str(results), "--experiments", str(folder)])
    assert status == 1
    err = capsys.readouterr()
    assert re.search(r"cell fig6/[0-9a-f]{16} \(LSPI, HelicopterHover-PB-v0, paper protocol, "
                     r"seed 0\) failed: ValueError: ", err.err)
    assert ("7 cells run, 0 taken from the same run in another figure, 0 already done, "
            "1 failed") in err.out
    assert len(result_files(results / "fig6")) == 7


@pytest.mark.integration
def test_the_same_cell_twice_gives_the_same_numbers(smoke):
    cell = next(c for c in expand("smoke", ["fig3"]) if c.config["env_id"] == "Acrobot-PB-v0"
                and c.config["variant"] == {"pool_best": 10, "pool_uniform": 100})
    first, second = run_cell(cell).document, run_cell(cell).document
    assert numbers(first) == numbers(second)
    assert numbers(first) == numbers(read_result(result_path(smoke[0], cell.config)))


def _environment(name: str) -> str | None:
    return os.environ.get(name)


def _worker(item: int) -> tuple[str, str | None, int]:
    return distributed.get_worker().address, os.environ.get("OMP_NUM_THREADS"), item * item


@pytest.mark.integration
def test_local_workers_are_single_threaded():
    assert list(run_tasks(_environment, ["OMP_NUM_THREADS"], "local", 1)) == [
        ("OMP_NUM_THREADS", "1")]


@pytest.mark.integration
def test_dask_local_cluster_has_two_single_threaded_loopback_workers():
    outcomes = sorted(run_tasks(_worker, list(range(8)), "dask", workers=2),
                      key=lambda outcome: outcome[0])
    assert [result[2] for _, result in outcomes] == [k * k for k in range(8)]
    addresses = {result[0] for _, result in outcomes}
    assert len(addresses) == 2
    assert all(a.startswith("tcp://127.0.0.1:") for a in addresses)
    assert {result[1] for _, result in outcomes} == {"1"}


@pytest.mark.integration
def test_dask_scheduler_runs_a_grid_like_the_local_workers(smoke, tmp_path):
    results = tmp_path / "results"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        summary = run_leaderboard("smoke", ["fig5", "fig6"], executor="dask",
                                  scheduler=cluster.scheduler_address, results_dir=results,
                                  progress=False)
    assert summary.failed == [] and summary.ran == 10
    for figure in ("fig5", "fig6"):
        files = result_files(results / figure)
        assert set(files) == set(result_files(smoke[0] / figure))
        for name in files:
            assert numbers(read_result(results / figure / name)) == numbers(
                read_result(smoke[0] / figure / name))


# ----- train and evaluate --------------------------------------------------------------


def _row(out: str) -> list[float]:
    """(greedy mean, CI low, CI high, IQM, stochastic mean, episodes) of an evaluate row."""
    line = out.strip().splitlines()[-1]
    cells = [c.strip() for c in line.strip("|").split("|")]
    low, high = cells[2].strip("[]").split(", ")
    return [float(cells[1]), float(low), float(high), float(cells[3]), float(cells[4]),
            float(cells[5])]


def _controller_mean(results: Path, controller: str) -> float:
    cell = next(c for c in expand("smoke", ["fig4"]) if c.config["controller"] == controller)
    return read_result(result_path(results, cell.config))["evaluations"][0]["greedy"]["mean"]


@pytest.mark.integration
def test_evaluate_scores_callables_like_the_leaderboard(smoke, tmp_path, monkeypatch, capsys):
    (tmp_path / "my_policies.py").write_text(
        "import numpy as np\n\n"
        "def nearer(observations):\n"
        "    return (np.asarray(observations)[:, 0] >= 5).astype(np.int64)\n\n"
        "class Nearer:\n"
        "    def act(self, observations, deterministic=False):\n"
        "        return nearer(observations)\n\n"
        "NEARER = Nearer()\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    expected = _controller_mean(smoke[0], "nearer-exit")
    for agent in ("my_policies:nearer", "my_policies:NEARER",
                  "agents.reference:CorridorNearerExitPolicy"):
        assert main(["evaluate", CORRIDOR, "--agent", agent, "--episodes", "3"]) == 0
        out = capsys.readouterr().out
        assert f"| {agent} |" in out and "3 held-out episodes (reset seed 1000000" in out
        mean, low, high, _, stochastic, episodes = _row(out)
        assert mean == stochastic == pytest.approx(expected, abs=0.005)
        assert low <= mean <= high and episodes == 3


@pytest.mark.integration
def test_train_then_evaluate_reproduces_the_cell(smoke, tmp_path, capsys):
    out = tmp_path / "policyboost.json"
    assert main(["train", CORRIDOR, "--learner", "policyboost", "--config", "default",
                 "--iterations", "2", "--trajectories", "4", "--seed", "0",
                 "--out", str(out)]) == 0
    assert f"saved to {out}" in capsys.readouterr().out
    cell = next(c for c in expand("smoke", ["fig4"]) if c.config["env_id"] == CORRIDOR
                and c.config["label"] == "PolicyBoost (default)")
    document = read_result(result_path(smoke[0], cell.config))
    assert agents.load(out).get_params() == cell.config["params"]
    for agent in (out, smoke[0] / document["policy_file"]):
        assert main(["evaluate", CORRIDOR, "--agent", str(agent), "--episodes", "3"]) == 0
        mean, *_, stochastic, _ = _row(capsys.readouterr().out)
        final = document["evaluations"][-1]
        assert mean == pytest.approx(final["greedy"]["mean"], abs=0.005)
        assert stochastic == pytest.approx(final["stochastic"]["mean"], abs=0.005)


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["evaluate", CORRIDOR, "--agent", "no_such_module:policy"],
         ["invalid agent 'no_such_module:policy'", "cannot import"]),
        (["evaluate", CORRIDOR, "--agent", "numpy:pi"], ["'numpy:pi'", "not callable"]),
        (["evaluate", CORRIDOR, "--agent", "numpy:no_such_name"], ["has no 'no_such_name'"]),
        (["evaluate", CORRIDOR, "--agent", "missing-file.json"],
         ["'missing-file.json'", "not a file, expected a saved learner's path or module:callable"]),
        (["train", CORRIDOR, "--learner", "nppg", "--config", "tunde", "--out", "x.json"],
         ["unknown configuration 'tunde'", "tuned, authors"]),
        (["train", CORRIDOR, "--learner", "nppg", "--iterations", "0", "--out", "x.json"],
         ["invalid iterations 0"]),
        (["leaderboard", "--profile", "smoke", "--scheduler", "tcp://127.0.0.1:1"],
         ["--scheduler needs --executor dask"]),
        (["leaderboard", "--profile", "smoke", "--experiments", "no-such-dir"],
         ["invalid experiments directory 'no-such-dir'"]),
    ],
)
def test_bad_command_arguments_are_one_clear_line(capsys, args, expected):
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    for part in expected:
        assert part in err


@pytest.mark.integration
def test_unknown_figure_and_files_that_are_no_learner(smoke, capsys):
    assert main(["leaderboard", "--profile", "smoke", "--only", "fig8"]) == 2
    assert "unknown figure 'fig8': expected one of fig1" in capsys.readouterr().err
    fig4 = expand("smoke", ["fig4"])
    optimum = result_path(smoke[0], next(c for c in fig4 if c.config["kind"] == "optimum").config)
    corridor = next(c for c in fig4 if c.save_policy and c.config["env_id"] == CORRIDOR)
    policy = smoke[0] / read_result(result_path(smoke[0], corridor.config))["policy_file"]
    for env, agent, expected in (
        (CORRIDOR, optimum, "expected the keys learner, params"),  # a result, not a learner
        ("MountainCar-PB-v0", policy, "invalid observations of shape (2, 2)"),  # another env
    ):
        assert main(["evaluate", env, "--agent", str(agent), "--episodes", "2"]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and expected in err


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
