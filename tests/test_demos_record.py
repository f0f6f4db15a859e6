"""The pygame recorder, driven headless (SDL's dummy video driver) with posted key events."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import demos
import pb_envs
from demos.controls import CONTROLS
from demos.format import read
from demos.record import MAX_FPS, Recorder
from pb_bench.commands.cli import main as pb_bench
from pb_envs.rendering import import_pygame

pygame = import_pygame()


def press(*keys):
    for key in keys:
        pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=key))


def frames(recorder, n):
    """Run ``n`` frames (fewer if the session ends); how many ran."""
    for count in range(n):
        if not recorder.frame():
            return count
    return n


def until_done(recorder, limit=20_000):
    """Frames until the episode being played ends (or the session does)."""
    episode = recorder.episode
    for _ in range(limit):
        if not recorder.frame() or recorder.episode != episode:
            return
    raise AssertionError("the episode did not end")


@pytest.fixture
def lines():
    return []


def make(tmp_path, lines, env_id="CorridorWorld-PB-v0", **kwargs):
    kwargs = {"episodes": 2, "seed": 5, "fps": MAX_FPS, **kwargs}
    return Recorder(env_id, tmp_path / "demo.npz", echo=lines.append, **kwargs)


def test_the_window_shows_the_env_and_the_strip(tmp_path, lines):
    recorder = make(tmp_path, lines)
    frames(recorder, 1)
    window = pygame.display.get_surface()
    frame = recorder.env.render()
    height, width = frame.shape[:2]
    assert window.get_size()[0] == width and window.get_size()[1] > height
    # Waiting for the first key: the env's frame under a banner in the middle; the
    # strip below is the recorder's, not the env's.
    shown = np.transpose(pygame.surfarray.array3d(window), (1, 0, 2))
    np.testing.assert_array_equal(shown[:10], frame[:10])
    assert (shown[height + 2 :, :, :] != 255).all(axis=2).mean() > 0.8
    assert lines[0].startswith("recording CorridorWorld-PB-v0 to ")
    assert "reset seeds 5..6" in lines[0]
    recorder.stop()
    recorder.close()


def test_waits_for_a_move_key_and_the_last_key_stays_the_move(tmp_path, lines):
    recorder = make(tmp_path, lines)
    assert frames(recorder, 5) == 5 and recorder.actions == []  # nothing before a key
    press(pygame.K_LEFT)
    frames(recorder, 3)
    assert recorder.actions == [0, 0, 0]  # the key is released, the move stays
    press(pygame.K_d)  # WASD too
    frames(recorder, 2)
    assert recorder.actions == [0, 0, 0, 1, 1]
    recorder.stop()
    recorder.close()


def test_pause_stops_the_steps_and_p_resumes(tmp_path, lines):
    recorder = make(tmp_path, lines)
    press(pygame.K_LEFT)
    frames(recorder, 4)
    tick_before = len(recorder.actions)
    press(pygame.K_p)
    frames(recorder, 10)
    assert recorder.paused and len(recorder.actions) == tick_before
    state = recorder.env.unwrapped.state.copy()
    frames(recorder, 3)
    np.testing.assert_array_equal(recorder.env.unwrapped.state, state)
    press(pygame.K_p)
    frames(recorder, 2)
    assert not recorder.paused and len(recorder.actions) == tick_before + 2
    recorder.stop()
    recorder.close()


def test_speed_keys(tmp_path, lines):
    recorder = make(tmp_path, lines, fps=25)
    press(pygame.K_PLUS)
    frames(recorder, 1)
    assert recorder.fps == 30
    press(pygame.K_MINUS, pygame.K_KP_MINUS, pygame.K_MINUS)
    frames(recorder, 1)
    assert recorder.fps == 15
    for _ in range(40):
        press(pygame.K_MINUS)
    frames(recorder, 1)
    assert recorder.fps == 1
    recorder.stop()
    recorder.close()


def test_quitting_mid_episode_keeps_every_finished_episode(tmp_path, lines):
    recorder = make(tmp_path, lines, episodes=3)
    press(pygame.K_LEFT)
    until_done(recorder)
    assert recorder.episode == 1 and len(read(recorder.out)) == 1  # saved at once
    assert recorder.actions == [] and recorder.action is None  # waits for the next key
    press(pygame.K_RIGHT)
    frames(recorder, 7)
    press(pygame.K_ESCAPE)
    assert not recorder.frame()
    kept = recorder.close()
    assert len(kept) == 1
    assert any("episode 2 dropped, unfinished after 7 steps" in line for line in lines)
    assert "kept 1 finished episode(s)" in lines[-1] and "replayed exactly" in lines[-1]
    (episode,) = read(recorder.out)
    assert episode.source == "human" and episode.seed == 5
    assert (episode.actions == 0).all() and episode.goal_reached
    (trajectory,) = demos.load(recorder.out)
    assert trajectory.length == episode.length == episode.score


def test_closing_the_window_stops_and_without_a_finished_episode_writes_nothing(tmp_path, lines):
    recorder = make(tmp_path, lines)
    press(pygame.K_LEFT)
    frames(recorder, 3)
    pygame.event.post(pygame.event.Event(pygame.QUIT))
    assert not recorder.frame()
    assert recorder.close() == []
    assert not recorder.out.exists()
    assert "no finished episode: nothing written" in lines[-1]


@pytest.mark.slow
def test_a_whole_game_of_pacman_loads_validates_and_replays(tmp_path, lines):
    """A Ms. Pac-Man game held LEFT, then UP (W) from tick 100, until the game is over, at
    the fastest speed; the file is a valid recording in every configuration."""
    recorder = make(tmp_path, lines, env_id=pb_envs.PACMAN_ID, episodes=1, seed=11)
    assert recorder.env_kwargs == {"obs_type": "features", "decision": "tick",
                                   "ghosts": "random"}
    press(pygame.K_LEFT)
    frames(recorder, 100)
    press(pygame.K_w)
    until_done(recorder)
    assert recorder.done and not recorder.frame()
    (kept,) = recorder.close()
    (episode,) = read(recorder.out)
    assert episode.seed == kept.seed == 11
    assert set(episode.actions[:100].tolist()) == {3} and set(episode.actions[100:]) == {0}
    assert episode.terminated and not episode.goal_reached  # game over
    assert episode.probabilities is None and episode.score > 0
    (junction,) = demos.load(recorder.out, decision="junction", obs_type="grid")
    (tick,) = demos.load(recorder.out)
    assert tick.length == episode.length and junction.length < tick.length
    assert junction.total_return == tick.total_return == episode.score
    np.testing.assert_array_equal(tick.behaviour_probs, 1.0)


def test_every_recordable_env_has_its_documented_keys():
    keys = {env_id: controls.keys for env_id, controls in CONTROLS.items()}
    assert keys["CorridorWorld-PB-v0"] == {"left": 0, "a": 0, "right": 1, "d": 1}
    for env_id in ("MountainCar-PB-v0", "Acrobot-PB-v0"):
        assert keys[env_id] == {"left": 0, "a": 0, "down": 1, "s": 1, "right": 2, "d": 2}
    assert keys[pb_envs.PACMAN_ID] == {
        "up": 0, "w": 0, "right": 1, "d": 1, "down": 2, "s": 2, "left": 3, "a": 3,
    }
    for env_id, controls in CONTROLS.items():
        space = gym.make(env_id).action_space
        assert set(controls.keys.values()) <= set(range(space.n))
        assert len(controls.action_names) == space.n


def test_acrobot_torques_from_the_keys(tmp_path, lines):
    recorder = make(tmp_path, lines, env_id="Acrobot-PB-v0", episodes=1)
    for key, action in ((pygame.K_LEFT, 0), (pygame.K_s, 1), (pygame.K_RIGHT, 2)):
        press(key)
        frames(recorder, 1)
        assert recorder.actions[-1] == action
    recorder.stop()
    recorder.close()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"env_id": "HelicopterHover-PB-v0"}, "unknown env id 'HelicopterHover-PB-v0'"),
        ({"out": "demo.txt"}, "expected a file name ending in .npz"),
        ({"episodes": 0}, "invalid episodes 0"),
        ({"seed": -1}, "invalid seed -1"),
        ({"fps": 0}, "invalid fps 0"),
        ({"fps": 5000}, "invalid fps 5000"),
    ],
)
def test_bad_arguments_are_clear_errors(tmp_path, kwargs, message):
    arguments = {"env_id": "CorridorWorld-PB-v0", "out": tmp_path / "d.npz", **kwargs}
    with pytest.raises(ValueError, match=message):
        Recorder(arguments.pop("env_id"), arguments.pop("out"), **arguments)


def test_an_existing_file_is_refused_unless_overwrite(tmp_path, lines):
    path = tmp_path / "demo.npz"
    path.write_bytes(b"precious")
    with pytest.raises(ValueError, match=r"the file exists \(pass --overwrite to replace it\)"):
        Recorder("CorridorWorld-PB-v0", path)
    recorder = Recorder("CorridorWorld-PB-v0", path, overwrite=True, fps=MAX_FPS,
                        echo=lines.append)
    press(pygame.K_RIGHT)
    frames(recorder, 2)
    recorder.stop()
    recorder.close()
    assert path.read_bytes() == b"precious"  # nothing finished: the old file stays


@pytest.mark.parametrize(
    ("out", "problem"),
    [
        ("a-file/demo.npz", "'{tmp}/a-file' is a file, expected a directory"),
        ("a-file/deeper/demo.npz", "'{tmp}/a-file' is a file, expected a directory"),
        ("folder.npz", "a directory, expected a file name"),
    ],
)
def test_the_output_path_is_checked_before_anyone_plays(tmp_path, lines, capsys, out, problem):
    (tmp_path / "a-file").write_text("x")
    (tmp_path / "folder.npz").mkdir()
    path = tmp_path / out
    expected = f"invalid --out {str(path)!r}: {problem.format(tmp=tmp_path)}"
    with pytest.raises(ValueError) as caught:
        Recorder("CorridorWorld-PB-v0", path, echo=lines.append)
    assert str(caught.value) == expected
    assert lines == []  # refused before the window opened and the session was announced
    with pytest.raises(SystemExit) as exit_info:
        pb_bench(["record", "CorridorWorld-PB-v0", "--out", str(path)])
    assert exit_info.value.code == 2
    assert capsys.readouterr().err == f"pb-bench record: error: {expected}\n"


def test_a_directory_that_cannot_be_written_is_refused_before_anyone_plays(tmp_path, lines):
    folder = tmp_path / "read-only"
    folder.mkdir()
    folder.chmod(0o500)
    # Permissions do not stop root; sysfs refuses a new file to root too.
    refusing = Path("/sys") if os.geteuid() == 0 else folder
    path = refusing / "demo.npz"
    try:
        with pytest.raises(ValueError, match=rf"^invalid --out '{path}': cannot write in "
                                             rf"'{refusing}' \(.+\)$"):
            Recorder("CorridorWorld-PB-v0", path, echo=lines.append)
        assert lines == []
    finally:
        folder.chmod(0o700)


def test_pb_bench_record_runs_the_recorder(tmp_path, capsys):
    out = tmp_path / "cli.npz"
    pygame.display.init()
    pygame.display.set_mode((10, 10))
    press(pygame.K_LEFT)  # queued before the recorder opens its window
    assert pb_bench(["record", "CorridorWorld-PB-v0", "--out", str(out), "--seed", "2",
                     "--fps", "1000"]) == 0
    printed = capsys.readouterr().out
    assert "episode 1/1: score" in printed and "replayed exactly" in printed
    (episode,) = read(out)
    assert episode.seed == 2 and (episode.actions == 0).all()
    with pytest.raises(SystemExit) as exit_info:
        pb_bench(["record", "CorridorWorld-PB-v0", "--out", str(out)])
    assert exit_info.value.code == 2
    assert "the file exists" in capsys.readouterr().err


@pytest.mark.integration
def test_python_m_demos_record_help_and_errors():
    result = subprocess.run(
        [sys.executable, "-m", "demos.record", "--help"], capture_output=True, text=True,
        check=True,
    )
    assert "--episodes" in result.stdout and "Esc" in result.stdout
    result = subprocess.run(
        [sys.executable, "-m", "demos.record", "Pong-v9", "--out", "x.npz"],
        capture_output=True, text=True,
    )
    assert result.returncode == 2
    assert "python -m demos.record: error: unknown env id 'Pong-v9'" in result.stderr
