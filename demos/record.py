"""The demo recorder: a person plays an env in a pygame window, and every finished episode
is written to a demonstration file (:mod:`demos.format`).

    python -m demos.record ENV_ID --out FILE [--episodes N] [--seed S] [--fps F] [--overwrite]
    pb-bench record ENV_ID --out FILE ...      (the same options)

The window shows the env's own renderer (``render_mode="rgb_array"``) and, below it, a
strip with the state of the recording (a red "REC" while playing, the episode, the
score, the step, the move, the speed) and the keys (:mod:`demos.controls`: arrows or
WASD for the moves, P pause, +/- speed, Esc stop). Each episode waits for the first
move key; the last move key pressed stays the move. Ms. Pac-Man runs at
:data:`~demos.controls.PACMAN_FPS` ticks per second by default (the simulator's pace),
the classic envs at their ``render_fps``; ``--fps`` sets the start speed, +/- change it.

Episode k is reset with the seed S + k (``--seed S``; by default a fresh seed from the
OS, printed and stored). Every finished episode is saved at once (the whole file
rewritten atomically), so Esc, closing the window or a crash keeps every finished
episode; the unfinished one is dropped, and the recorder says so. The file is then
read back and replayed (:func:`demos.load`) before the recorder reports success. Pac-Man
is recorded tick by tick (``decision="tick"``); :func:`demos.load` cuts the recording
into junction steps when asked.

``--out`` must end in ``.npz``, in a directory that can be written (or created), checked
before the window opens (:func:`pb_core.files.check_output_path`); an existing file is
refused unless ``--overwrite``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import pb_envs
from demos.controls import (
    COMMON_HELP,
    CONTROLS,
    FASTER_KEYS,
    PAUSE_KEYS,
    SLOWER_KEYS,
    STOP_KEYS,
)
from demos.format import Episode, constructor_kwargs, save
from demos.replay import load
from pb_core.checks import check_positive_int, check_seed
from pb_core.files import check_output_path
from pb_core.scoring import scoring_of
from pb_envs.rendering import import_pygame

SPEEDS = (1, 2, 3, 4, 5, 6, 8, 10, 12, 15, 20, 25, 30, 40, 50, 60, 80, 100, 150, 200, 300, 500,
          1000)
"""The speeds that + and - step through, steps per second."""
MAX_FPS = SPEEDS[-1]
UI_FPS = 30
"""Frames per second while waiting or paused (no step is taken)."""
DRAW_FPS = 60
"""At most this many frames a second are drawn: above it steps run without a frame each
(nobody sees 1000 frames a second, and drawing one costs a few milliseconds)."""
LINE_HEIGHT = 22
STRIP_HEIGHT = 4 * LINE_HEIGHT + 8
FONT_SIZES = (24, 22, 20, 18, 16)
"""The strip's font is the largest of these that fits its longest line in the window."""
STRIP_COLOUR = (24, 24, 32)
TEXT_COLOUR = (235, 235, 235)
HELP_COLOUR = (170, 170, 190)
REC_RED = (230, 40, 40)
PAUSE_YELLOW = (250, 210, 60)
SOURCE = "human"


def fresh_seed() -> int:
    """A seed from the OS's entropy (what ``--seed`` defaults to)."""
    return int(np.random.SeedSequence().generate_state(1)[0] % 2**31)


class Recorder:
    """One recording session (module docstring); :meth:`frame` runs one frame, so that a
    test can post pygame events between frames; :meth:`run` runs to the end."""

    def __init__(
        self,
        env_id: str,
        out: str | Path,
        episodes: int = 1,
        seed: int | None = None,
        fps: int | None = None,
        overwrite: bool = False,
        echo: Callable[[str], None] = print,
    ):
        if env_id not in CONTROLS:
            raise ValueError(
                f"unknown env id {env_id!r}: expected one of {', '.join(CONTROLS)} "
                "(the envs with recorder keys)"
            )
        if Path(out).suffix != ".npz":
            raise ValueError(f"invalid --out {str(out)!r}: expected a file name ending in .npz")
        # Before anyone plays: a path that cannot be written would lose the first episode.
        self.out = check_output_path(out, overwrite=overwrite)
        self.n_episodes = check_positive_int("episodes", episodes)
        self.seed = fresh_seed() if seed is None else check_seed(seed)
        self.controls = CONTROLS[env_id]
        self.env_id = env_id
        self.env_kwargs = constructor_kwargs(
            env_id, {"decision": "tick"} if env_id == pb_envs.PACMAN_ID else None
        )
        self.env = gym.make(env_id, render_mode="rgb_array", **self.env_kwargs)
        default_fps = self.controls.default_fps or self.env.metadata.get("render_fps", UI_FPS)
        self.fps = default_fps if fps is None else check_positive_int("fps", fps)
        if self.fps > MAX_FPS:
            raise ValueError(f"invalid fps {fps!r}: expected an int in 1..{MAX_FPS}")
        self.scoring = scoring_of(self.env.unwrapped)
        self.echo = echo
        self.finished: list[Episode] = []
        self.last_message = ""
        self.pygame = import_pygame()
        self.pygame.display.init()
        self.pygame.font.init()
        self.env.reset(seed=self.seed)
        height, width = self.env.render().shape[:2]
        self.font = self._fitting_font(width - 20)
        self.big_font = self.pygame.font.Font(None, 30)
        self.frame_size = (width, height)
        self.window = self.pygame.display.set_mode((width, height + STRIP_HEIGHT))
        self.pygame.display.set_caption(f"Recording {env_id} to {self.out.name}")
        self.clock = self.pygame.time.Clock()
        self.drawn_at = -DRAW_FPS  # the first frame is drawn
        self.episode = 0
        self.stopped = False
        last = self.seed + self.n_episodes - 1
        seeds = f"reset seeds {self.seed}..{last}" if last > self.seed else f"reset seed {last}"
        self.echo(
            f"recording {env_id} to {self.out}: {self.n_episodes} episode(s), {seeds}, "
            f"{self.fps} steps/s"
        )
        self._begin_episode()

    # ----- the session -----------------------------------------------------------------

    @property
    def done(self) -> bool:
        return self.stopped or self.episode >= self.n_episodes

    def _begin_episode(self) -> None:
        self.env.reset(seed=self.seed + self.episode)
        self.actions: list[int] = []
        self.rewards: list[float] = []
        self.info: dict[str, Any] = {}
        self.action: int | None = None  # None: waiting for the first move key
        self.paused = False

    def _finish_episode(self, terminated: bool, truncated: bool) -> None:
        length, total = len(self.actions), float(np.sum(self.rewards))
        goal = bool(self.scoring.goal_reached(np.array([terminated]), self.info)[0])
        score = self.scoring.headline(length, total, goal, int(self.env.spec.max_episode_steps))
        self.finished.append(
            Episode(
                env_id=self.env_id,
                env_kwargs=self.env_kwargs,
                seed=self.seed + self.episode,
                source=SOURCE,
                actions=np.array(self.actions, dtype=np.int64),
                rewards=np.array(self.rewards, dtype=np.float64),
                score=score,
                terminated=terminated,
                truncated=truncated,
                goal_reached=goal,
            )
        )
        save(self.out, self.finished)
        self.last_message = f"Episode {self.episode + 1} over: score {score:g}"
        self.echo(
            f"episode {self.episode + 1}/{self.n_episodes}: score {score:g}, {length} steps, "
            f"{'goal reached' if goal else 'ended' if terminated else 'time limit'}; "
            f"saved ({len(self.finished)} in {self.out})"
        )
        self.episode += 1
        if not self.done:
            self._begin_episode()

    def stop(self) -> None:
        """Esc or the window closed: the unfinished episode, if any, is dropped."""
        if self.done:
            return
        self.stopped = True
        steps = len(self.actions)
        if steps:
            self.echo(
                f"stopped: episode {self.episode + 1} dropped, unfinished after {steps} steps "
                f"(score {self.score():g})"
            )
        else:
            self.echo(f"stopped before episode {self.episode + 1} began")

    def score(self) -> float:
        return float(self.info.get("score", np.sum(self.rewards)))

    # ----- one frame -------------------------------------------------------------------

    def _handle(self, event: Any) -> None:
        pygame = self.pygame
        if event.type == pygame.QUIT:
            self.stop()
            return
        if event.type != pygame.KEYDOWN:
            return
        name = pygame.key.name(event.key)
        if name in STOP_KEYS:
            self.stop()
        elif name in PAUSE_KEYS and self.action is not None:
            self.paused = not self.paused
        elif name in FASTER_KEYS:
            self.fps = next((s for s in SPEEDS if s > self.fps), MAX_FPS)
        elif name in SLOWER_KEYS:
            self.fps = next((s for s in reversed(SPEEDS) if s < self.fps), SPEEDS[0])
        elif name in self.controls.keys:
            self.action = self.controls.keys[name]

    def _step(self) -> None:
        _, reward, terminated, truncated, self.info = self.env.step(self.action)
        self.actions.append(self.action)
        self.rewards.append(float(reward))
        if terminated or truncated:
            self._finish_episode(bool(terminated), bool(truncated))

    def frame(self) -> bool:
        """Handle the events, take a step if playing, draw; False once the session is over."""
        for event in self.pygame.event.get():
            self._handle(event)
            if self.done:
                break
        playing = not self.done and self.action is not None and not self.paused
        if playing:
            self._step()
        if self.done:
            return False
        now = self.pygame.time.get_ticks()
        if not playing or now - self.drawn_at >= 1000 / DRAW_FPS:
            self._draw()
            self.drawn_at = now
        self.clock.tick(self.fps if playing else UI_FPS)
        return True

    def _fitting_font(self, width: int) -> Any:
        longest = max(
            (self.controls.help, COMMON_HELP, "REC   episode 10/10   score 14400   step 4000"),
            key=len,
        )
        for size in FONT_SIZES:
            font = self.pygame.font.Font(None, size)
            if font.size(longest)[0] <= width:
                return font
        return font

    def _text(self, text: str, colour: tuple[int, int, int], at: tuple[int, int]) -> Any:
        image = self.font.render(text, True, colour)
        rect = image.get_rect(topleft=at)
        self.window.blit(image, rect)
        return rect

    def _draw(self) -> None:
        pygame = self.pygame
        frame = self.env.render()
        self.window.blit(pygame.surfarray.make_surface(frame.swapaxes(0, 1)), (0, 0))
        width, height = self.frame_size
        pygame.draw.rect(self.window, STRIP_COLOUR, (0, height, width, STRIP_HEIGHT))
        if self.action is None:
            badge, colour = "READY", PAUSE_YELLOW
        elif self.paused:
            badge, colour = "PAUSED", PAUSE_YELLOW
        else:
            badge, colour = "REC", REC_RED
        y = height + 5
        if badge == "REC":
            pygame.draw.circle(self.window, REC_RED, (14, y + LINE_HEIGHT // 2 - 1), 6)
        rect = self._text(badge, colour, (26, y))
        label = "score" if self.scoring.metric == "score" else "return"
        move = "-" if self.action is None else self.controls.action_names[self.action]
        status = (
            f"episode {self.episode + 1}/{self.n_episodes}   {label} {self.score():g}   "
            f"step {len(self.actions)}"
        )
        self._text(status, TEXT_COLOUR, (rect.right + 12, y))
        self._text(f"move {move}   speed {self.fps} steps/s", TEXT_COLOUR, (10, y + LINE_HEIGHT))
        self._text(self.controls.help, HELP_COLOUR, (10, y + 2 * LINE_HEIGHT))
        self._text(COMMON_HELP, HELP_COLOUR, (10, y + 3 * LINE_HEIGHT))
        if self.action is None:
            lines = [self.last_message] if self.last_message else []
            self._banner([*lines, f"Press a move key to start episode {self.episode + 1}"])
        elif self.paused:
            self._banner(["PAUSED", "Press P to resume"])
        pygame.display.flip()

    def _banner(self, lines: list[str]) -> None:
        """Lines of text on a dark box in the middle of the env's frame."""
        pygame = self.pygame
        images = [self.big_font.render(line, True, PAUSE_YELLOW) for line in lines]
        width, height = self.frame_size
        box_w = min(width - 8, max(image.get_width() for image in images) + 24)
        box_h = sum(image.get_height() + 4 for image in images) + 16
        box = pygame.Surface((box_w, box_h), pygame.SRCALPHA)
        box.fill((0, 0, 0, 215))
        pygame.draw.rect(box, PAUSE_YELLOW, box.get_rect(), 2)
        top = (height - box_h) // 2
        self.window.blit(box, ((width - box_w) // 2, top))
        y = top + 10
        for image in images:
            self.window.blit(image, image.get_rect(midtop=(width // 2, y)))
            y += image.get_height() + 4

    def close(self) -> list[Episode]:
        """End the session: the report, the check that the file replays; the episodes kept."""
        self.pygame.display.quit()
        self.env.close()
        if not self.finished:
            self.echo(f"no finished episode: nothing written to {self.out}")
            return []
        load(self.out)
        self.echo(
            f"kept {len(self.finished)} finished episode(s) in {self.out} (read back and "
            "replayed exactly)"
        )
        return self.finished

    def run(self) -> list[Episode]:
        try:
            while self.frame():
                pass
        except KeyboardInterrupt:
            self.stop()
        return self.close()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The recorder's options (``python -m demos.record`` and ``pb-bench record``)."""
    parser.add_argument("env_id", metavar="ENV_ID", help=f"one of {', '.join(CONTROLS)}")
    parser.add_argument("--out", required=True, type=Path, metavar="FILE",
                        help="the demo file to write (.npz)")
    parser.add_argument("--episodes", type=int, default=1, metavar="N",
                        help="episodes to record (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=None, metavar="S",
                        help="reset seed of the first episode, S + k for episode k "
                             "(default: a fresh seed, printed)")
    parser.add_argument("--fps", type=int, default=None, metavar="F",
                        help=f"steps per second at the start (Ms. Pac-Man "
                             f"{CONTROLS[pb_envs.PACMAN_ID].default_fps}, the others their "
                             "render_fps); +/- change it")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing --out")


def run_from_args(args: argparse.Namespace, prog: str) -> int:
    try:
        recorder = Recorder(
            args.env_id, args.out, args.episodes, args.seed, args.fps, args.overwrite
        )
    except ValueError as error:
        print(f"{prog}: error: {error}", file=sys.stderr)
        return 2
    recorder.run()
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m demos.record", description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_arguments(parser)
    return run_from_args(parser.parse_args(argv), "python -m demos.record")


if __name__ == "__main__":
    sys.exit(main())
