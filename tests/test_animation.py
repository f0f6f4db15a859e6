"""figures/pacman.gif (pb_bench.reporting.animation): the junction game drawn tick by tick."""

import io
import shutil

import gymnasium as gym
import numpy as np
import pytest
from PIL import Image

import agents
from pb_bench.reporting import animation
from pb_bench.reporting.report import write_report
from pb_bench.reporting.tables import load_results
from pb_envs.pacman.env import PacManEnv

import report_fixture as fx

JUNCTION = {"decision": "junction"}


def _hashed_policy(observations):
    """A deterministic policy that still wanders: the move is a hash of the observation."""
    return (np.abs(observations).sum(axis=1) * 1000).astype(np.int64) % 5


def _play(decision, seed):
    env = PacManEnv(decision=decision)
    observation, _ = env.reset(seed=seed)
    ticks = steps = 0
    while True:
        observation, _, terminated, truncated, info = env.step(
            int(_hashed_policy(observation[None])[0]))
        ticks, steps = ticks + info["ticks"], steps + 1
        if terminated or truncated:
            return info["score"], ticks, steps, info["goal_reached"]


@pytest.mark.slow
@pytest.mark.parametrize("decision", ["junction", "tick"])
def test_the_tick_by_tick_game_is_the_decision_game(decision):
    game = animation.play_ticks(_hashed_policy, 1_000_000, decision=decision, every=50)
    assert (game.score, game.ticks, game.decisions, game.cleared) == _play(decision, 1_000_000)
    if decision == "junction":
        assert game.decisions < game.ticks / 3  # corridors are followed without asking
    assert len(game.frames) == 1 + game.ticks // 50 + (game.ticks % 50 > 0)
    undrawn = animation.play_ticks(_hashed_policy, 1_000_000, decision=decision, every=0)
    assert (undrawn.score, undrawn.ticks, undrawn.frames) == (game.score, game.ticks, [])
    assert game.frames[0].shape == (568, 448, 3)


@pytest.mark.slow
def test_the_gif_holds_every_frame_and_is_reproducible():
    game = animation.play_ticks(_hashed_policy, 7, every=40)
    data = animation.gif_bytes(game.frames)
    assert data == animation.gif_bytes(game.frames)
    image = Image.open(io.BytesIO(data))
    assert image.format == "GIF" and image.size == (448, 568)
    assert image.n_frames == len(game.frames)
    image.seek(image.n_frames - 1)
    assert image.info["duration"] == animation.LAST_FRAME_MS
    # one palette for all frames keeps the maze, Ms. Pac-Man and the ghosts exact; only
    # some anti-aliased pixels of the text may take a neighbouring colour
    exact = np.all(np.asarray(image.convert("RGB")) == game.frames[-1], axis=2).mean()
    assert exact > 0.995


def test_bad_decision_is_a_clear_error():
    with pytest.raises(ValueError, match="decision"):
        animation.play_ticks(_hashed_policy, 0, decision="corner")


@pytest.mark.integration
def test_the_report_draws_the_best_kept_pacman_policy(tmp_path):
    results, out = tmp_path / "results", tmp_path / "out"
    learner = agents.make("policyboost", n_trajectories=4)
    learner.learn(gym.make_vec("PacMan-PB-v0", num_envs=4, decision="junction"), 1, seed=0)
    learner.save(tmp_path / "pacman.json")
    best, plain = None, []
    for cell in fx.fixture_cells(seeds=2, iterations=4):
        config = cell["config"]
        if config["figure"] == "fig7" and config["kind"] == "learner":
            # at junction decisions, as the leaderboard's Figure 7
            config = {**config, "env_kwargs": JUNCTION}
            cell = fx.document(config, cell["evaluations"][-1]["greedy"]["mean"])
            plain.append(cell)
            policy = f"fig7/{cell['hash']}.policy.json"
            (results / "fig7").mkdir(parents=True, exist_ok=True)
            shutil.copy(tmp_path / "pacman.json", results / policy)
            cell = {**cell, "policy_file": policy}
            final = cell["evaluations"][-1]["greedy"]["mean"]
            if best is None or final > best[0]:
                best = (final, config["label"], config["seed"])
        fx.write(results, cell)
    report = write_report(results, out)
    gif = out / "figures" / "pacman.gif"
    assert gif in report.figures
    learner = agents.load(tmp_path / "pacman.json")
    seeds = range(1_000_000, 1_000_000 + animation.CANDIDATE_GAMES)
    scores = [s.score for s in (
        animation.play_ticks(animation.learner_policy(learner, seed), seed, **JUNCTION, every=0)
        for seed in seeds)]
    median = sorted(zip(scores, seeds, strict=True))[(len(scores) - 1) // 2][1]
    game = animation.play_ticks(animation.learner_policy(learner, median), median, **JUNCTION)
    assert game.score == scores[median - 1_000_000]
    markdown = report.markdown.read_text()
    assert f"{best[1]}, seed {best[2]} (the best final greedy score" in markdown
    assert f"the game of seed {median:,}, {game.score:,} points in {game.ticks:,} ticks" in (
        markdown)
    assert "![Ms. Pac-Man's first level](figures/pacman.gif)" in markdown
    # Drawn again from the same results (the report's own call, without its figures).
    animation.pacman_gif(load_results(results), tmp_path / "again.gif")
    assert (tmp_path / "again.gif").read_bytes() == gif.read_bytes()
    for path in (results / "fig7").glob("*.policy.json"):
        path.unlink()
    for cell in plain:  # the same cells, no policy kept
        fx.write(results, cell)
    write_report(results, out)
    assert not gif.exists()
    assert "Not drawn: no Figure 7 learner cell kept its policy." in report.markdown.read_text()
