"""Bad input to the pb-bench commands (issue 22, part 3): each gets one line naming the bad
value and what was expected, before any work, and changes nothing."""

from __future__ import annotations

import re

import pytest
from path_helpers import unwritable_directory

import pb_bench.commands.train
import pb_bench.reporting.report
import pb_bench.running.leaderboard
from pb_bench.commands.cli import main

CORRIDOR = "CorridorWorld-PB-v0"


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return err


def _no_work(*args, **kwargs):
    raise AssertionError("the command started its work before checking its output path")


# ----- output paths: checked before the work, one overwrite rule --------------------------


def test_train_checks_out_before_training_and_overwrites_only_when_asked(
        tmp_path, monkeypatch, capsys):
    existing = tmp_path / "model.json"
    existing.write_text("kept")
    a_file = tmp_path / "a-file"
    a_file.write_text("")
    unwritable = unwritable_directory(tmp_path)
    train = ["train", CORRIDOR, "--learner", "nppg", "--iterations", "1", "--trajectories", "2"]
    with monkeypatch.context() as patch:
        patch.setattr(pb_bench.commands.train, "training_env", _no_work)
        for out, expected in (
            (a_file / "model.json", f"invalid --out '{a_file}/model.json': '{a_file}' is a file, "
             "expected a directory"),
            (unwritable / "model.json", f"invalid --out '{unwritable}/model.json': cannot write "
             f"in '{unwritable}'"),
            (existing, f"invalid --out '{existing}': the file exists (pass --overwrite to "
             "replace it)"),
            (tmp_path, f"invalid --out '{tmp_path}': a directory, expected a file name"),
        ):
            assert main([*train, "--out", str(out)]) == 2
            assert _one_line(capsys).startswith(f"pb-bench train: error: {expected}")
    assert existing.read_text() == "kept"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file", "model.json", "read-only"]
    assert main([*train, "--out", str(existing), "--overwrite"]) == 0
    assert '"learner": "nppg"' in existing.read_text()


def test_leaderboard_checks_results_before_any_cell(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(pb_bench.running.leaderboard, "expand", _no_work)
    a_file = tmp_path / "a-file"
    a_file.write_text("")
    unwritable = unwritable_directory(tmp_path)
    for results, expected in (
        (a_file, f"invalid --results '{a_file}': a file, expected a directory"),
        (a_file / "results", f"invalid --results '{a_file}/results': '{a_file}' is a file"),
        (unwritable / "results", f"invalid --results '{unwritable}/results': cannot write in "
         f"'{unwritable}'"),
    ):
        assert main(["leaderboard", "--profile", "smoke", "--results", str(results)]) == 2
        assert _one_line(capsys).startswith(f"pb-bench leaderboard: error: {expected}")


def test_report_checks_out_before_reading_results(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(pb_bench.reporting.report, "load_results", _no_work)
    monkeypatch.setattr(pb_bench.reporting.report, "collect", _no_work)
    a_file = tmp_path / "a-file"
    a_file.write_text("")
    unwritable = unwritable_directory(tmp_path)
    for out, expected in (
        (a_file, f"invalid --out '{a_file}': a file, expected a directory"),
        (a_file / "report", f"'{a_file}' is a file, expected a directory"),
        (unwritable, f"invalid --out '{unwritable}': cannot write in '{unwritable}'"),
    ):
        with pytest.raises(SystemExit) as exit_info:
            main(["report", "--results", str(tmp_path), "--out", str(out)])
        assert exit_info.value.code == 2
        err = _one_line(capsys)
        assert err.startswith("pb-bench report: error: ") and expected in err


# ----- huge counts: refused with what would fit ------------------------------------------


@pytest.mark.parametrize(
    ("args", "prog", "name"),
    [
        (["train", CORRIDOR, "--learner", "nppg", "--trajectories", str(10**12), "--out", "{out}"],
         "pb-bench train", "trajectories"),
        (["evaluate", CORRIDOR, "--agent", "agents.reference:CorridorNearerExitPolicy",
          "--episodes", str(10**12)], "pb-bench evaluate", "episodes"),
        (["rollout", CORRIDOR, "--episodes", str(10**12)], "pb-bench rollout", "episodes"),
    ],
)
def test_a_huge_count_is_refused_with_what_would_fit(tmp_path, capsys, args, prog, name):
    out = tmp_path / "model.json"
    argv = [arg.format(out=out) for arg in args]
    try:
        status = main(argv)
    except SystemExit as exit_info:
        status = exit_info.code
    assert status == 2
    err = _one_line(capsys)
    match = re.fullmatch(
        rf"{prog}: error: invalid {name} {10**12}: {10**12} episodes of {CORRIDOR} \(up to 200 "
        rf"steps each\) need up to [\d.]+ TiB, [\d.]+ GiB of memory is available: expected at "
        r"most ([\d,]+)", err)
    assert match is not None, err
    assert 1_000 < int(match.group(1).replace(",", "")) < 10**12
    assert not out.exists()


# ----- the actions of a user's agent: exactly in the space, or one line -----------------

BAD_POLICIES = '''
import numpy as np


def constant(value):
    return lambda observations: np.full(len(observations), value)


above_one, below_one, negative, not_a_number, seven = (
    constant(1.9), constant(0.7), constant(-0.5), constant(np.nan), constant(7))


def flat(observations):
    return np.zeros(len(observations))


def one_action(observations):
    return 0


def per_observation(observation):
    position, velocity = observation
    return int(velocity > 0)


def out_of_bounds(observations):
    return np.full((len(observations), 4), 1.5)


class Halves:
    def act(self, observations, deterministic=False):
        return np.full(len(observations), 0.5)


HALVES = Halves()
'''


@pytest.fixture
def bad_policies(tmp_path, monkeypatch):
    (tmp_path / "bad_policies.py").write_text(BAD_POLICIES)
    monkeypatch.syspath_prepend(str(tmp_path))
    return "bad_policies"


DISCRETE = ("expected int actions in Discrete(2), an array of shape (3,) for the batch of 3 "
            "observations")


@pytest.mark.parametrize(
    ("env_id", "agent", "episodes", "message"),
    [
        (CORRIDOR, "above_one", 3, "invalid action 1.9 (float64) from agent "
         f"'bad_policies:above_one': {DISCRETE}"),
        (CORRIDOR, "below_one", 3, f"invalid action 0.7 (float64) from agent "
         f"'bad_policies:below_one': {DISCRETE}"),
        (CORRIDOR, "negative", 3, f"invalid action -0.5 (float64) from agent "
         f"'bad_policies:negative': {DISCRETE}"),
        (CORRIDOR, "not_a_number", 3, f"invalid action nan (float64) from agent "
         f"'bad_policies:not_a_number': {DISCRETE}"),
        (CORRIDOR, "seven", 3, f"invalid action 7 (int64) from agent 'bad_policies:seven': "
         f"{DISCRETE}"),
        (CORRIDOR, "HALVES", 3, f"invalid action 0.5 (float64) from agent 'bad_policies:HALVES': "
         f"{DISCRETE}"),
        (CORRIDOR, "one_action", 3, "invalid actions of shape () from agent "
         f"'bad_policies:one_action': {DISCRETE}"),
        ("HelicopterHover-PB-v0", "flat", 4, "invalid actions of shape (4,) from agent "
         "'bad_policies:flat': expected float actions in Box(-1.0, 1.0, (4,), float64), an "
         "array of shape (4, 4) for the batch of 4 observations"),
        ("HelicopterHover-PB-v0", "out_of_bounds", 4, "invalid action [1.5, 1.5, 1.5, 1.5] "
         "(float64) from agent 'bad_policies:out_of_bounds': expected float actions in "
         "Box(-1.0, 1.0, (4,), float64), an array of shape (4, 4) for the batch of 4 "
         "observations"),
        ("MountainCar-PB-v0", "per_observation", 3, "invalid agent 'bad_policies:per_observation': "
         "it raised ValueError (too many values to unpack (expected 2)) on a batch of "
         "observations of shape (3, 2): the policy receives a batch (n, *observation_shape) "
         "and must return a batch of n actions, expected int actions in Discrete(3), an array "
         "of shape (3,) for the batch of 3 observations"),
    ],
)
def test_an_agents_action_not_exactly_in_the_space_is_one_line(
        bad_policies, capsys, env_id, agent, episodes, message):
    status = main(["evaluate", env_id, "--agent", f"{bad_policies}:{agent}",
                   "--episodes", str(episodes)])
    assert status == 2
    assert _one_line(capsys) == f"pb-bench evaluate: error: {message}"
