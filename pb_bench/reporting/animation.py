"""``figures/pacman.gif``: the best Ms. Pac-Man policy of Figure 7 playing its first level,
drawn with the env's own pygame frames.

The learners play at junction decisions (``decision="junction"``, ``leaderboard.toml``):
one step runs a move and then follows the corridor to the next decision point
(:func:`pb_envs.pacman.play.play`). To draw every tick, :func:`play_ticks` plays the same
game on a ``decision="tick"`` env: it asks the policy at the ticks where a junction step
would start (the reset, and after a tick that :func:`~pb_envs.pacman.play.ends_junction_step`)
and otherwise takes the corridor's move, the one the junction step takes. Both envs draw
from the generator once per tick in the same order, so it is the junction game, tick by
tick: same score, same ticks (tested).

The game drawn is the median-scoring of :data:`CANDIDATE_GAMES` single-env games, reset
with the evaluation's first seeds (``protocol.md``: the held-out seeds; the
leaderboard's own evaluation plays its 20 episodes as one batch, whose games differ from
a single env's). Every :data:`TICKS_PER_FRAME`-th tick becomes a frame of
:data:`FRAME_MS` (about three times the game's speed); the last frame is held for
:data:`LAST_FRAME_MS`. All frames share one palette: the 256 most frequent colours of a
sample of them, exactly (the frames have a few hundred colours, most of them the text's
anti-aliasing, which takes its nearest palette colour). The same game gives the same
bytes.
"""

from __future__ import annotations

import io
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from PIL import Image

from pb_bench.reporting.tables import Results
from pb_bench.results import read_result
from pb_bench.running.evaluation import tie_generator
from pb_core.checks import check_choice
from pb_core.files import write_atomically
from pb_envs.pacman.env import PacManEnv
from pb_envs.pacman.play import DECISIONS, ends_junction_step
from pb_envs.pacman.tables import tables

TICKS_PER_FRAME = 3
FRAME_MS = 40
LAST_FRAME_MS = 3000
CANDIDATE_GAMES = 9
"""Games scored to choose the one drawn (its median)."""
PALETTE_SAMPLE_EVERY = 25
"""The palette is fitted to every 25th frame and the last, stacked."""

Policy = Callable[[np.ndarray], np.ndarray]
"""A batch of observations to their actions (a learner's greedy ``act``)."""


@dataclass(frozen=True)
class Game:
    """One first-level game drawn tick by tick."""

    frames: list[np.ndarray]
    score: int
    ticks: int
    decisions: int
    cleared: bool


def play_ticks(policy: Policy, seed: int, decision: str = "tick", obs_type: str = "features",
               ghosts: str = "random", every: int = TICKS_PER_FRAME) -> Game:
    """Play the game of ``policy`` at ``decision`` points from a reset with ``seed`` one
    tick at a time (module docstring; ``"tick"``: the policy decides every tick), keeping
    the frame of the start and of every ``every``-th tick (``every=0``: no frames, the
    game only)."""
    decision = check_choice("decision", decision, DECISIONS)
    drawn = every > 0
    env = PacManEnv(render_mode="rgb_array" if drawn else None, obs_type=obs_type,
                    decision="tick", ghosts=ghosts)
    try:
        observation, _ = env.reset(seed=seed)
        frames = [env.render()] if drawn else []
        corridor = tables().options
        ticks = decisions = 0
        decide, over, info = True, False, {}
        while not over:
            game = env.game
            if decide:
                action = int(np.asarray(policy(observation[None]))[0])
                decisions += 1
            else:
                action = int(corridor[game.pacman[0], game.pacman_dir[0], 0])
            observation, _, terminated, truncated, info = env.step(action)
            ticks += 1
            over = terminated or truncated
            decide = decision == "tick" or bool(
                ends_junction_step(env.game, np.array([info["life_lost"]]))[0])
            if drawn and (ticks % every == 0 or over):
                frames.append(env.render())
        return Game(frames, info["score"], ticks, decisions, info["goal_reached"])
    finally:
        env.close()


class _Palette:
    """At most 256 colours, the most frequent of a sample of frames, kept exactly; any
    other colour is drawn with its nearest palette colour (a lookup table over 24-bit
    colours, filled as colours turn up)."""

    def __init__(self, sample: list[np.ndarray]):
        codes, counts = np.unique(np.concatenate([_codes(f).ravel() for f in sample]),
                                  return_counts=True)
        kept = np.sort(codes[np.argsort(-counts, kind="stable")[:256]])
        self.colours = np.stack([kept >> 16, (kept >> 8) & 255, kept & 255], 1).astype(np.int64)
        self.index = np.zeros(1 << 24, dtype=np.uint8)
        self.known = np.zeros(1 << 24, dtype=np.bool_)
        self.index[kept], self.known[kept] = np.arange(len(kept)), True

    def image(self, frame: np.ndarray) -> Image.Image:
        codes = _codes(frame)
        new = np.unique(codes[~self.known[codes]])
        if len(new):
            rgb = np.stack([new >> 16, (new >> 8) & 255, new & 255], 1)
            distances = ((rgb[:, None, :] - self.colours[None]) ** 2).sum(axis=2)
            self.index[new], self.known[new] = distances.argmin(axis=1), True
        image = Image.fromarray(self.index[codes], mode="P")
        image.putpalette(self.colours.astype(np.uint8).ravel().tolist())
        return image


def _codes(frame: np.ndarray) -> np.ndarray:
    """Each pixel's colour as one 24-bit integer."""
    rgb = frame.astype(np.int64)
    return (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]


def gif_bytes(frames: list[np.ndarray], frame_ms: int = FRAME_MS,
              last_frame_ms: int = LAST_FRAME_MS) -> bytes:
    """The frames as a looping GIF on one palette (module docstring)."""
    palette = _Palette([*frames[::PALETTE_SAMPLE_EVERY], frames[-1]])
    images = [palette.image(frame) for frame in frames]
    durations = [frame_ms] * (len(images) - 1) + [last_frame_ms]
    buffer = io.BytesIO()
    images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:],
                   duration=durations, loop=0, optimize=True)
    return buffer.getvalue()


def write_game_gif(game: Game, path: str | os.PathLike) -> None:
    """Write ``game``'s frames to ``path`` atomically."""
    data = gif_bytes(game.frames)
    write_atomically(path, lambda stream: stream.write(data))


def learner_policy(policy: Any, seed: int) -> Policy:
    """A learned policy's greedy action (:class:`agents.policy.Policy`, or a learner), the
    leaderboard's headline policy, in the game reset with ``seed``: its ties broken by that
    game's own tie generator (:func:`pb_bench.running.evaluation.tie_generator`,
    ``protocol.md``)."""
    rng = tie_generator(seed)
    return lambda observations: policy.act(observations, deterministic=True, rng=rng)


def best_pacman_cell(results: Results) -> pd.Series | None:
    """Figure 7's learner cell with a kept policy and the highest final greedy score (the
    lowest seed on ties), or None."""
    cells = results.cells
    kept = cells[(cells["figure"] == "fig7") & (cells["kind"] == "learner")
                 & cells["policy_file"].map(lambda f: isinstance(f, str))]
    if kept.empty:
        return None
    return kept.sort_values(["final", "seed"], ascending=[False, True]).iloc[0]


def pacman_gif(results: Results, path: str | os.PathLike) -> str | None:
    """Draw :func:`best_pacman_cell`'s policy to ``path`` and return the report's caption;
    None (and no file) when Figure 7 kept no policy. The game drawn is the median (the
    lower one) of :data:`CANDIDATE_GAMES` games from the evaluation's first seeds, so that
    one unlucky or lucky game does not stand for the policy."""
    import agents

    cell = best_pacman_cell(results)
    if cell is None:
        Path(path).unlink(missing_ok=True)
        return None
    config = read_result(results.root / cell["path"])["config"]
    first = config["evaluation"]["seed"]
    policy = agents.load_policy(results.root / cell["policy_file"])
    seeds = range(first, first + CANDIDATE_GAMES)
    scores = [play_ticks(learner_policy(policy, seed), seed, **config["env_kwargs"],
                         every=0).score for seed in seeds]
    ranked = sorted(zip(scores, seeds, strict=True))
    _, seed = ranked[(len(ranked) - 1) // 2]
    game = play_ticks(learner_policy(policy, seed), seed, **config["env_kwargs"])
    write_game_gif(game, path)
    ending = "clears the level" if game.cleared else "ends without clearing the level"
    return (
        f"{cell['label']}, seed {cell['seed']} (the best final greedy score of Figure 7's "
        f"kept policies, {cell['final']:,.0f} over the evaluation's episodes), plays the "
        f"median of {CANDIDATE_GAMES} games from single-env resets with seeds {first:,} to "
        f"{first + CANDIDATE_GAMES - 1:,} (scores {min(scores):,} to {max(scores):,}, mean "
        f"{np.mean(scores):,.0f}): the game of seed {seed:,}, {game.score:,} points in "
        f"{game.ticks:,} ticks and {game.decisions:,} decisions; it {ending}. One frame "
        f"every {TICKS_PER_FRAME} ticks, {FRAME_MS} ms each."
    )
