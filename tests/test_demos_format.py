"""The demonstration file format: round trips, tampered files, atomic writes."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from demo_helpers import (
    CORRIDOR,
    arrays_of,
    corridor_episode,
    metadata_of,
    write_edited,
)

import demos
from demos.format import FORMAT_VERSION, DemoFileError, Episode, read, save


@pytest.fixture(scope="module")
def corridor_episodes():
    return [corridor_episode(seed) for seed in (3, 4)]


@pytest.fixture
def corridor_file(tmp_path, corridor_episodes):
    path = tmp_path / "corridor.npz"
    save(path, corridor_episodes)
    return path


@pytest.fixture(scope="module")
def pacman_file(tmp_path_factory):
    """The first two shipped Ms. Pac-Man episodes."""
    path = tmp_path_factory.mktemp("pacman") / "two.npz"
    save(path, read(demos.SHIPPED_DEMOS)[:2])
    return path


def test_the_file_is_plain_numpy_and_documented_json(corridor_file, corridor_episodes):
    arrays = arrays_of(corridor_file)  # numpy alone, allow_pickle=False
    assert sorted(arrays) == ["actions_0", "actions_1", "metadata", "rewards_0", "rewards_1"]
    assert arrays["actions_0"].dtype == np.dtype("<i8")
    assert arrays["rewards_1"].dtype == np.dtype("<f8")
    document = metadata_of(arrays)
    assert document["format"] == "policyboost-bench-demos"
    assert document["format_version"] == FORMAT_VERSION == 1
    record = document["episodes"][1]
    assert record["env_id"] == CORRIDOR and record["seed"] == 4
    assert record["env_kwargs"] == {"fixed_start": False}  # every keyword, pinned
    assert record["package_version"] == "0.1.0" and record["source"] == "test: always left"
    assert record["length"] == len(arrays["actions_1"]) == corridor_episodes[1].length
    # Corridor World is scored in steps to the goal: the exit after every step walking left.
    assert record["terminated"] and record["goal_reached"] and not record["truncated"]
    assert record["score"] == record["length"]


def test_round_trip(corridor_file, corridor_episodes):
    for saved, loaded in zip(corridor_episodes, read(corridor_file), strict=True):
        for name in ("env_id", "env_kwargs", "seed", "source", "score", "terminated",
                     "truncated", "goal_reached", "package_version", "details"):
            assert getattr(loaded, name) == getattr(saved, name), name
        np.testing.assert_array_equal(loaded.actions, saved.actions)
        np.testing.assert_array_equal(loaded.rewards, saved.rewards)
        assert loaded.probabilities is None
    trajectories = demos.load(corridor_file)
    assert [t.length for t in trajectories] == [e.length for e in corridor_episodes]
    for trajectory, episode in zip(trajectories, corridor_episodes, strict=True):
        np.testing.assert_array_equal(trajectory.actions, episode.actions)
        np.testing.assert_array_equal(trajectory.rewards, episode.rewards)
        np.testing.assert_array_equal(trajectory.behaviour_probs, np.ones(episode.length))
        assert trajectory.headline == episode.score and trajectory.goal_reached


def test_probabilities_round_trip(tmp_path):
    episode = read(demos.SHIPPED_DEMOS)[0]
    path = tmp_path / "one.npz"
    save(path, [episode])
    (again,) = read(path)
    np.testing.assert_array_equal(again.probabilities, episode.probabilities)
    assert again.details == episode.details and again.details["wrong_turn_probability"] == 0.2
    (trajectory,) = demos.load(path)
    np.testing.assert_array_equal(trajectory.behaviour_probs, episode.probabilities)


def rejected(path, field, episode=None, match=""):
    """``demos.load(path)`` raises one DemoFileError naming the file, episode and field."""
    with pytest.raises(DemoFileError) as caught:
        demos.load(path)
    error = caught.value
    message = str(error)
    assert "\n" not in message
    assert message.startswith(f"invalid demo file '{path}': ")
    assert error.episode == episode and error.field == field, message
    place = "" if episode is None else f"episode {episode}, "
    assert f"{place}field '{field}'" in message
    assert re.search(match, message), message
    return message


def test_a_changed_action_is_rejected(pacman_file, tmp_path):
    arrays = arrays_of(pacman_file)
    actions = arrays["actions_1"].copy()
    # A move that changes the game: a different direction at the first tick.
    actions[0] = (actions[0] + 2) % 4
    arrays["actions_1"] = actions
    edited = write_edited(tmp_path / "changed.npz", arrays)
    rejected(edited, "actions", 1, "SHA-256 is not the one recorded")
    # With the digest forged too, the replay catches it.
    forged = write_edited(tmp_path / "forged.npz", arrays, rehash=(1, "actions"))
    rejected(forged, "rewards", 1, r"the reward of step \d+ is .* the file says .*replay from "
                                   r"seed \d+ departs")


def test_an_action_outside_the_space_is_rejected(corridor_file, tmp_path):
    arrays = arrays_of(corridor_file)
    arrays["actions_0"] = arrays["actions_0"].copy()
    arrays["actions_0"][5] = 2
    edited = write_edited(tmp_path / "bad.npz", arrays, rehash=(0, "actions"))
    rejected(edited, "actions", 0, r"2 at step 5 is not an action of Discrete\(2\)")


def test_a_truncated_array_is_rejected(pacman_file, tmp_path):
    arrays = arrays_of(pacman_file)
    arrays["rewards_0"] = arrays["rewards_0"][:-100]
    edited = write_edited(tmp_path / "short.npz", arrays, rehash=(0, "rewards"))
    rejected(edited, "rewards", 0, r"shape \(\d+,\): expected \(\d+,\), the episode's length")
    # Truncated consistently (arrays, length and digests): the replay is still running.
    arrays = arrays_of(pacman_file)
    document = metadata_of(arrays)
    for name in ("actions", "rewards", "probabilities"):
        arrays[f"{name}_0"] = arrays[f"{name}_0"][:-100]
        document["episodes"][0]["sha256"][name] = demos.format.digest(arrays[f"{name}_0"])
    document["episodes"][0]["length"] -= 100
    edited = write_edited(tmp_path / "cut.npz", arrays, document)
    rejected(edited, "length", 0, "still running after the file's")


def test_a_truncated_file_is_rejected(corridor_file, tmp_path):
    data = corridor_file.read_bytes()
    cut = tmp_path / "cut.npz"
    cut.write_bytes(data[: len(data) // 2])
    rejected(cut, "path", None, r"not a readable \.npz file")
    rejected(tmp_path / "missing.npz", "path", None, "no such file")


def test_a_file_that_is_not_a_npz_archive_is_rejected_saying_what_it_is(tmp_path):
    single = tmp_path / "x.npy"
    np.save(single, np.zeros(3))
    rejected(single, "path", None,
             r"not a readable \.npz file \(a single \.npy array: expected a \.npz archive "
             r"of arrays, as numpy\.savez writes\)$")
    text = tmp_path / "notes.npz"
    text.write_text("episode 1: left, left, right\n")
    message = rejected(text, "path", None,
                       r"not a readable \.npz file \(not a zip archive: expected a \.npz "
                       r"archive of arrays, as numpy\.savez writes\)$")
    assert "pickle" not in message
    (tmp_path / "folder.npz").mkdir()
    rejected(tmp_path / "folder.npz", "path", None, r"a directory: expected a \.npz file$")


def test_a_wrong_format_version_is_rejected(corridor_file, tmp_path):
    arrays = arrays_of(corridor_file)
    for version in (2, "1", True, None):
        document = metadata_of(arrays)
        document["format_version"] = version
        edited = write_edited(tmp_path / f"v{version}.npz", arrays, document)
        rejected(edited, "format_version", None,
                 rf"{re.escape(repr(version))}: this version of demos reads format version 1")


@pytest.mark.parametrize("field", ["seed", "env_id", "length", "source", "sha256", "score"])
def test_a_missing_field_is_rejected(corridor_file, tmp_path, field):
    arrays = arrays_of(corridor_file)
    document = metadata_of(arrays)
    del document["episodes"][1][field]
    rejected(write_edited(tmp_path / "missing.npz", arrays, document), field, 1, "missing")


def test_a_missing_array_or_metadata_is_rejected(corridor_file, tmp_path):
    arrays = arrays_of(corridor_file)
    del arrays["rewards_1"]
    rejected(write_edited(tmp_path / "no_rewards.npz", arrays), "rewards", 1,
             "the array rewards_1 is missing")
    arrays = arrays_of(corridor_file)
    del arrays["metadata"]
    path = tmp_path / "no_metadata.npz"
    np.savez_compressed(path, **arrays)
    rejected(path, "metadata", None, "missing")


def test_a_different_seed_is_rejected(pacman_file, corridor_file, tmp_path):
    for source, episode in ((pacman_file, 1), (corridor_file, 0)):
        arrays = arrays_of(source)
        document = metadata_of(arrays)
        document["episodes"][episode]["seed"] += 1
        edited = write_edited(tmp_path / f"seed_{episode}.npz", arrays, document)
        message = rejected(edited, "rewards", episode, "departs from the recording")
        assert f"seed {document['episodes'][episode]['seed']}" in message


def test_other_tampering_is_rejected(corridor_file, tmp_path):
    arrays = arrays_of(corridor_file)
    cases = [
        (lambda d: d["episodes"][0].update(score=7.0), "score", 0, "the file says 7.0"),
        (lambda d: d["episodes"][0].update(goal_reached=False), "goal_reached", 0, ""),
        (lambda d: d["episodes"][0].update(env_id="Pong-v9"), "env_id", 0, "not a registered"),
        (lambda d: d["episodes"][0].update(env_kwargs={"speed": 3}), "env_kwargs", 0,
         "has no keyword 'speed'"),
        (lambda d: d["episodes"][1].update(terminated=False), "terminated", 1, "not finished"),
        (lambda d: d["episodes"][1].update(extra=1), "extra", 1, "not a field of format"),
        (lambda d: d.update(format="other"), "format", None, ""),
    ]
    for index, (edit, field, episode, match) in enumerate(cases):
        document = metadata_of(arrays)
        edit(document)
        rejected(write_edited(tmp_path / f"case{index}.npz", arrays, document), field, episode,
                 match)
    extra = dict(arrays, stray_2=np.zeros(3))
    rejected(write_edited(tmp_path / "stray.npz", extra), "stray_2", None, "no episode has")


def test_nothing_is_half_loaded(tmp_path, corridor_episodes):
    """A file whose last episode is bad yields an error, not its first episodes."""
    path = tmp_path / "mixed.npz"
    save(path, corridor_episodes)
    arrays = arrays_of(path)
    document = metadata_of(arrays)
    document["episodes"][1]["seed"] = 99
    write_edited(path, arrays, document)
    result = None
    with pytest.raises(DemoFileError, match="episode 1"):
        result = demos.load(path)
    assert result is None
    assert len(demos.load(path, episodes=[0])) == 1  # an explicit choice of the good one


def test_save_checks_every_episode_and_writes_nothing_on_error(tmp_path, corridor_episodes):
    path = tmp_path / "out.npz"
    good = corridor_episodes[0]
    bad = Episode(**{**vars(good), "actions": good.actions[:-1]})
    with pytest.raises(DemoFileError, match=r"episode 1, field 'rewards': shape"):
        save(path, [good, bad])
    with pytest.raises(DemoFileError, match="field 'actions'"):
        save(path, [Episode(**{**vars(good), "actions": good.actions.astype(np.int32)})])
    with pytest.raises(DemoFileError, match=r"does not end in \.npz"):
        save(tmp_path / "out.txt", [good])
    with pytest.raises(DemoFileError, match="no episode to save"):
        save(path, [])
    assert list(tmp_path.iterdir()) == []


def test_a_failed_write_leaves_no_file_and_keeps_the_old_one(tmp_path, corridor_episodes,
                                                            monkeypatch):
    path = tmp_path / "demos.npz"

    def broken(stream, **arrays):
        stream.write(b"half a file")
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez_compressed", broken)
    with pytest.raises(OSError, match="disk full"):
        save(path, corridor_episodes)
    assert list(tmp_path.iterdir()) == []  # neither the file nor a temporary one
    monkeypatch.undo()
    save(path, corridor_episodes[:1])
    before = path.read_bytes()
    monkeypatch.setattr(np, "savez_compressed", broken)
    with pytest.raises(OSError):
        save(path, corridor_episodes)
    assert path.read_bytes() == before and len(read(path)) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demos.npz"]


def test_metadata_is_json_and_errors_name_the_bad_value(corridor_file, tmp_path):
    arrays = arrays_of(corridor_file)
    arrays["metadata"] = np.array("{not json")
    path = tmp_path / "broken.npz"
    np.savez_compressed(path, **arrays)
    rejected(path, "metadata", None, "not JSON")
    document = metadata_of(arrays_of(corridor_file))
    document["episodes"][0]["seed"] = -3
    rejected(write_edited(tmp_path / "neg.npz", arrays_of(corridor_file), document), "seed", 0,
             "-3 is not a non-negative int")
    json.dumps(document)  # still plain JSON
