"""pb_core: the shared checks, atomic files, episode scoring and the trajectory record."""

import json
import os
import stat
import tempfile
from pathlib import Path

import numpy as np
import pytest
from path_helpers import unwritable_directory

from pb_core.checks import check_choice, check_number, check_positive_int, check_seed
from pb_core.files import (
    check_output_directory,
    check_output_path,
    write_atomically,
    write_json_atomically,
)
from pb_core.schema import FieldChecker, is_finite_number
from pb_core.scoring import (
    GAME_SCORE,
    HOVERING_STEPS,
    RETURN,
    STEPS_TO_GOAL,
    EpisodeScoring,
    scoring_of,
)
from pb_core.trajectory import Trajectory


@pytest.mark.parametrize("seed", ["1", 1.0, True, -1, None])
def test_a_bad_seed_is_a_value_error(seed):
    with pytest.raises(ValueError, match=rf"^invalid seed {seed!r}: expected a non-negative int$"):
        check_seed(seed)


def test_checks_accept_numpy_scalars_and_name_the_bad_value():
    assert check_seed(np.int64(3)) == 3 and type(check_seed(np.int64(3))) is int
    assert check_positive_int("m", np.int32(2)) == 2
    with pytest.raises(ValueError, match=r"^invalid m 0: expected an int >= 1$"):
        check_positive_int("m", 0)
    with pytest.raises(ValueError, match=r"^invalid eta 0.0: expected a number > 0.0$"):
        check_number("eta", 0.0, 0.0, open_low=True)
    with pytest.raises(ValueError, match=r"^invalid mode 'x': expected one of 'a', 'b' or None$"):
        check_choice("mode", "x", ("a", "b"), more=" or None")


def test_atomic_write_leaves_no_temporary_and_a_group_readable_file(tmp_path):
    path = tmp_path / "sub" / "result.json"
    old_mask = os.umask(0o022)
    try:
        write_json_atomically(path, {"a": 1})
    finally:
        os.umask(old_mask)
    assert json.loads(path.read_text()) == {"a": 1}
    assert stat.S_IMODE(path.stat().st_mode) == 0o644
    assert [p.name for p in path.parent.iterdir()] == ["result.json"]


def test_a_failed_write_keeps_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "result.json"
    path.write_text("old")

    def fail(stream):
        stream.write(b"half")
        raise RuntimeError("crash")

    with pytest.raises(RuntimeError, match="crash"):
        write_atomically(path, fail)
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["result.json"]


def _trajectory(rewards, goal_reached, scoring, terminated=True, horizon=10):
    n = len(rewards)
    return Trajectory(
        np.zeros((n, 1)), np.zeros(n, dtype=np.int64), np.ones(n), np.array(rewards, float),
        terminated=terminated, truncated=not terminated, goal_reached=goal_reached,
        horizon=horizon, scoring=scoring,
    )


def can_create_a_file_in(folder) -> bool:
    try:
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


@pytest.fixture
def read_only_directory(tmp_path):
    """A directory no file can be created in: one without write permission, or, for root
    (whom permissions do not stop), sysfs."""
    folder = tmp_path / "read-only"
    folder.mkdir()
    folder.chmod(0o500)
    refusing = [d for d in (folder, Path("/sys")) if not can_create_a_file_in(d)]
    if not refusing:
        pytest.skip("no directory here refuses a new file")
    yield refusing[0]
    folder.chmod(0o700)


def test_a_new_output_path_in_a_writable_directory_is_accepted(tmp_path):
    path = check_output_path(tmp_path / "out.json", overwrite=False)
    assert path == tmp_path / "out.json" and not path.exists()
    # A missing directory is created by the write, not by the check.
    deeper = check_output_path(tmp_path / "missing" / "out.json", overwrite=False)
    assert deeper == tmp_path / "missing" / "out.json"
    assert list(tmp_path.iterdir()) == []  # checked, nothing left behind
    (tmp_path / "old.json").write_text("{}")
    assert check_output_path(str(tmp_path / "old.json"), overwrite=True) == tmp_path / "old.json"
    assert (tmp_path / "old.json").read_text() == "{}"


def test_a_bad_output_path_is_one_line_naming_it(tmp_path, read_only_directory):
    (tmp_path / "a-file").write_text("x")
    (tmp_path / "old.json").write_text("{}")
    (tmp_path / "folder").mkdir()
    cases = [
        (tmp_path / "a-file" / "out.json", "'{parent}' is a file, expected a directory"),
        (tmp_path / "a-file" / "deeper" / "out.json",
         f"'{tmp_path / 'a-file'}' is a file, expected a directory"),
        (tmp_path / "folder", "a directory, expected a file name"),
        (tmp_path / "old.json", "the file exists (pass --overwrite to replace it)"),
        (os.path.join(read_only_directory, "out.json"), "cannot write in '{parent}'"),
    ]
    for path, problem in cases:
        with pytest.raises(ValueError) as caught:
            check_output_path(path, overwrite=False)
        message = str(caught.value)
        expected = problem.format(parent=os.path.dirname(path))
        assert message.startswith(f"invalid --out {str(path)!r}: {expected}"), message
        assert "\n" not in message
    assert (tmp_path / "old.json").read_text() == "{}"


def test_steps_to_goal_holds_the_goal_reward_only_when_the_goal_was_reached():
    goal = _trajectory([-1.0, -1.0, 1.0], True, STEPS_TO_GOAL)
    assert goal.trajectory_reward == pytest.approx((-1 - 1 + 1 + 1 * 7) / 10)
    assert goal.headline == 3.0
    unfinished = _trajectory([-1.0] * 10, False, STEPS_TO_GOAL, terminated=False)
    assert unfinished.trajectory_reward == -1.0 and unfinished.headline == 10.0


def test_a_game_over_is_not_a_goal_and_scores_its_return():
    # A Pac-Man death on a pill tick: the last reward is not held for the horizon.
    death = _trajectory([10.0, 0.0, 10.0], False, GAME_SCORE, horizon=100)
    assert death.trajectory_reward == pytest.approx(20.0 / 100)
    assert death.headline == 20.0
    cleared = _trajectory([10.0, 50.0], True, GAME_SCORE, horizon=100)
    assert cleared.trajectory_reward == pytest.approx(60.0 / 100)


def test_hovering_steps_count_steps_until_the_crash():
    crash = _trajectory([-1.0, -2.0, -500.0], False, HOVERING_STEPS, horizon=6000)
    assert crash.headline == 3.0 and not crash.goal_reached
    assert crash.trajectory_reward == pytest.approx(-503.0 / 6000)


def test_goal_reached_reads_where_the_scoring_says():
    terminated = np.array([True, True, False])
    assert STEPS_TO_GOAL.goal_reached(terminated, {}).tolist() == [True, True, False]
    assert HOVERING_STEPS.goal_reached(terminated, {}).tolist() == [False, False, False]
    info = {"goal_reached": np.array([False, True, True])}
    assert GAME_SCORE.goal_reached(terminated, info).tolist() == [False, True, False]
    with pytest.raises(ValueError, match="info\\['goal_reached'\\]"):
        GAME_SCORE.goal_reached(terminated, {})


def test_scoring_declarations_are_checked():
    with pytest.raises(ValueError, match="invalid metric 'time'"):
        EpisodeScoring("time", "none")
    with pytest.raises(ValueError, match="needs a goal"):
        EpisodeScoring("steps_to_goal", "none")

    class Env:
        def __init__(self, metadata):
            self.metadata = metadata

    assert scoring_of(Env({})) == RETURN
    with pytest.raises(ValueError, match=r"expected a pb_core\.scoring\.EpisodeScoring"):
        scoring_of(Env({"episode_scoring": "steps"}))


def test_a_seed_splits_into_numbered_streams():
    from pb_core.seeds import seed_int, split_seed

    streams = split_seed(7, 3)
    assert [s.spawn_key for s in streams] == [(0,), (1,), (2,)]
    assert [seed_int(s) for s in split_seed(7, 2)] == [seed_int(s) for s in streams[:2]]
    assert seed_int(streams[0]) == int(np.random.SeedSequence(7).spawn(1)[0].generate_state(1)[0])
    with pytest.raises(ValueError, match="invalid seed '7'"):
        split_seed("7", 2)


def test_an_atomic_write_never_changes_the_umask(tmp_path, monkeypatch):
    # Setting the umask to read it would give a file another thread creates meanwhile
    # mode 0666: the write must leave the process's umask alone.
    plain = tmp_path / "plain.json"
    plain.write_text("{}")  # the mode a plain open gives, under the test's umask

    def refuse(mask):
        raise AssertionError(f"os.umask({mask:#o}) changed the process's umask")

    monkeypatch.setattr(os, "umask", refuse)
    path = tmp_path / "result.json"
    write_json_atomically(path, {"a": 1})
    assert stat.S_IMODE(path.stat().st_mode) == stat.S_IMODE(plain.stat().st_mode)
    assert json.loads(path.read_text()) == {"a": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plain.json", "result.json"]


def test_an_output_path_is_checked_without_creating_anything(tmp_path):
    existing = tmp_path / "model.json"
    existing.write_text("kept")
    assert check_output_path(tmp_path / "new" / "model.json", overwrite=False) == (
        tmp_path / "new" / "model.json")
    assert check_output_path(existing, overwrite=True) == existing
    assert check_output_directory(tmp_path / "a" / "b", name="--results") == tmp_path / "a" / "b"
    unwritable = unwritable_directory(tmp_path)
    for path, overwrite, message in (
        (existing, False, rf"^invalid --out '{existing}': the file exists \(pass --overwrite "
         r"to replace it\)$"),
        (tmp_path, True, rf"^invalid --out '{tmp_path}': a directory, expected a file name$"),
        (existing / "x.json", True, rf"^invalid --out '{existing}/x.json': '{existing}' is a "
         r"file, expected a directory$"),
        (unwritable / "sub" / "x.json", True,
         rf"^invalid --out '{unwritable}/sub/x.json': cannot write in '{unwritable}' \(.+\)$"),
    ):
        with pytest.raises(ValueError, match=message):
            check_output_path(path, overwrite=overwrite)
    for path, message in (
        (existing, rf"^invalid --results '{existing}': a file, expected a directory$"),
        (existing / "results", rf"'{existing}' is a file, expected a directory$"),
        (unwritable, rf"^invalid --results '{unwritable}': cannot write in '{unwritable}'"),
    ):
        with pytest.raises(ValueError, match=message):
            check_output_directory(path, name="--results")
    assert existing.read_text() == "kept"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.json", "read-only"]
    assert list((tmp_path / "read-only").iterdir()) == []


class FormatError(ValueError):
    pass


def _checker(**words):
    return FieldChecker(lambda field, problem: FormatError(f"invalid x.json: {field} {problem}"),
                        **words)


@pytest.mark.parametrize(("check", "message"), [
    (lambda c: c.present({}, "seed"), "invalid x.json: seed is missing"),
    (lambda c: c.present({}, "seed", "config.seed"), "invalid x.json: config.seed is missing"),
    (lambda c: c.integer(True, "seed"), "invalid x.json: seed is True, expected an int"),
    (lambda c: c.integer(1.0, "seed", 0), "invalid x.json: seed is 1.0, expected an int >= 0"),
    (lambda c: c.integer(-1, "seed", 0), "invalid x.json: seed is -1, expected an int >= 0"),
    (lambda c: c.number(float("nan"), "mean"), "invalid x.json: mean is nan, expected a finite "
                                                "number"),
    (lambda c: c.number(float("-inf"), "mean"), "invalid x.json: mean is -inf, expected a "
                                                 "finite number"),
    (lambda c: c.number(False, "mean"), "invalid x.json: mean is False, expected a finite "
                                         "number"),
    (lambda c: c.number("1", "mean"), "invalid x.json: mean is '1', expected a finite number"),
    (lambda c: c.string(1, "label"), "invalid x.json: label is 1, expected a string"),
    (lambda c: c.string("", "label", non_empty=True), "invalid x.json: label is '', expected a "
                                                      "non-empty string"),
    (lambda c: c.string("fig9", "figure", ("fig1", "fig2")), "invalid x.json: figure is 'fig9', "
                                                             "expected one of fig1, fig2"),
    (lambda c: c.boolean(1, "flag"), "invalid x.json: flag is 1, expected a bool"),
    (lambda c: c.boolean(0, "flag", expected="true or false"), "invalid x.json: flag is 0, "
                                                               "expected true or false"),
    (lambda c: c.table([], "params"), "invalid x.json: params is [], expected an object"),
    (lambda c: c.array({}, "history"), "invalid x.json: history is {}, expected a list"),
])
def test_the_field_checker_raises_the_formats_error_with_one_line(check, message):
    with pytest.raises(FormatError) as caught:
        check(_checker())
    assert str(caught.value) == message


def test_the_field_checker_takes_the_formats_wording_and_returns_the_value():
    checker = _checker(wording=lambda value, expected: f"{value!r} is not {expected}",
                       missing="missing")
    with pytest.raises(FormatError, match=r"^invalid x\.json: seed -1 is not a non-negative int$"):
        checker.integer(-1, "seed", 0, expected="a non-negative int")
    with pytest.raises(FormatError, match=r"^invalid x\.json: seed missing$"):
        checker.present({"other": 1}, "seed")
    assert checker.integer(np.int64(3), "seed", 0) == 3
    assert type(checker.integer(np.int64(3), "seed", 0)) is int
    assert checker.number(np.float32(0.5), "mean") == 0.5
    assert checker.string("fig1", "figure", ("fig1",)) == "fig1"
    assert checker.present({"seed": None}, "seed") is None


def test_an_int_of_any_size_is_a_finite_number_and_a_bool_is_none():
    assert is_finite_number(10**400) and is_finite_number(np.int64(-5))
    assert is_finite_number(1e308) and not is_finite_number(float("inf"))
    assert not is_finite_number(True) and not is_finite_number(None)
    assert not is_finite_number(np.float64("nan"))
