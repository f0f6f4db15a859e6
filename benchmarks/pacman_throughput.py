"""Ms. Pac-Man ticks per second: the single env, the native vector env, and their peers.

Rows, all with random actions drawn before the clock starts and resets included:
``PacManEnv`` through ``gym.make`` (wrappers included) and unwrapped, with features,
grid observations and junction decisions; the native vector env at batch 50 and 1000;
its peer, Gymnasium's ``SyncVectorEnv`` over 50 single envs (what ``make_vec`` would
build without a native vector env); and the bare engine (``advance`` on a batch, no
observation) as the ceiling. A figure is game ticks per second summed over the batch
(a junction-mode step is several ticks). The ratio is the row over the goal (10,000
ticks/s single, 100,000 ticks/s batched) and, for the native vector env, over its
``SyncVectorEnv`` peer. Each figure is the best of ``--repeats`` timings.

Then the learners' sampling case: 50 rows of the native vector env (features), the
random controller, stepped until every row's episode has ended once, in NEXT_STEP mode
(the rows that ended are reset and played on, for nothing) and in DISABLED mode (they
are frozen: neither played nor observed). Both modes run the same ``--batches`` seeds;
printed are the steps, the game ticks played, the wall time summed over the batches
(best of ``--repeats``) and NEXT_STEP's time over each mode's, the speed-up.

    python benchmarks/pacman_throughput.py [--seconds 1.0] [--repeats 3] [--batches 5]
        [--learners-only]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
from env_throughput import best_of  # the sibling script's best-of-repeats timing
from gymnasium.vector import AutoresetMode

import pb_envs  # noqa: F401  (registers the ids)
from pb_envs.pacman.controllers import RandomController
from pb_envs.pacman.engine import advance, draw_uniforms
from pb_envs.pacman.env import PacManEnv
from pb_envs.pacman.ghosts import random_ghosts
from pb_envs.pacman.state import GameState

SINGLE_GOAL, BATCHED_GOAL = 10_000, 100_000
LEARNER_ROWS = 50


def single_rate(env: gym.Env, steps: int) -> float:
    actions = np.random.default_rng(0).integers(0, 5, size=steps).tolist()
    env.reset(seed=0)
    ticks = 0
    began = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, info = env.step(action)
        ticks += info["ticks"]
        if terminated or truncated:
            env.reset()
    return ticks / (time.perf_counter() - began)


def vector_rate(env: gym.vector.VectorEnv, steps: int) -> float:
    actions = np.random.default_rng(0).integers(0, 5, size=(steps, env.num_envs))
    env.reset(seed=0)
    ticks = 0
    began = time.perf_counter()
    for row in actions:
        *_, info = env.step(row)
        ticks += int(np.sum(info["ticks"]))
    return ticks / (time.perf_counter() - began)


def engine_rate(batch: int, steps: int) -> float:
    """Bare ticks of ``batch`` games (restarted when over), no observations or env."""
    rng = np.random.default_rng(0)
    actions = rng.integers(0, 5, size=(steps, batch))
    state = GameState(batch)
    began = time.perf_counter()
    for row in actions:
        advance(state, row, draw_uniforms(rng, batch), random_ghosts)
        over = state.terminated | state.truncated
        if over.any():
            state.put(over, GameState(int(over.sum())))
    return steps * batch / (time.perf_counter() - began)


def sync_vector(n: int) -> gym.vector.VectorEnv:
    return gym.vector.SyncVectorEnv([lambda: gym.make("PacMan-PB-v0") for _ in range(n)])


ROWS = (
    ("gym.make features", 1, lambda: gym.make("PacMan-PB-v0"), single_rate),
    ("unwrapped features", 1, lambda: PacManEnv(), single_rate),
    ("unwrapped grid", 1, lambda: PacManEnv(obs_type="grid"), single_rate),
    ("unwrapped junction", 1, lambda: PacManEnv(decision="junction"), single_rate),
    ("SyncVectorEnv x50 (peer)", 50, lambda: sync_vector(50), vector_rate),
    ("native vector features", 50, lambda: gym.make_vec("PacMan-PB-v0", num_envs=50), vector_rate),
    (
        "native vector grid",
        50,
        lambda: gym.make_vec("PacMan-PB-v0", num_envs=50, obs_type="grid"),
        vector_rate,
    ),
    (
        "native vector features",
        1000,
        lambda: gym.make_vec("PacMan-PB-v0", num_envs=1000),
        vector_rate,
    ),
)


def until_every_row_ended(mode: AutoresetMode, seed: int) -> tuple[float, int, int]:
    """One learners' batch: ``(seconds, steps, ticks played)`` until every row has ended."""
    env = gym.make_vec("PacMan-PB-v0", num_envs=LEARNER_ROWS, autoreset_mode=mode)
    controller = RandomController(env, seed=seed)
    ended = np.zeros(LEARNER_ROWS, dtype=np.bool_)
    steps = ticks = 0
    began = time.perf_counter()
    observations, _ = env.reset(seed=seed)
    while not ended.all():
        observations, _, terminated, truncated, info = env.step(controller.act(observations))
        ended |= terminated | truncated
        steps += 1
        ticks += int(info["ticks"].sum())
    return time.perf_counter() - began, steps, ticks


def learners_case(batches: int, repeats: int) -> None:
    print(
        f"\nlearners' case: {LEARNER_ROWS} rows, random controller, until every row's "
        f"episode ended once; {batches} batches (seeds 0..{batches - 1})"
    )
    print(
        f"{'autoreset mode':<16} {'steps':>8} {'ticks played':>13} {'seconds':>9} "
        f"{'speed-up':>9}"
    )
    baseline = None
    for mode in (AutoresetMode.NEXT_STEP, AutoresetMode.DISABLED):
        timings = []
        for _ in range(repeats):
            batches_run = [until_every_row_ended(mode, seed) for seed in range(batches)]
            timings.append(sum(seconds for seconds, _, _ in batches_run))
        seconds = min(timings)
        steps = sum(batch_steps for _, batch_steps, _ in batches_run)
        ticks = sum(batch_ticks for _, _, batch_ticks in batches_run)
        baseline = baseline or seconds
        print(f"{mode.name:<16} {steps:>8,} {ticks:>13,} {seconds:9.2f} {baseline / seconds:9.2f}")


def throughput(args: argparse.Namespace) -> None:
    """The ticks-per-second table."""
    print(f"{'variant':<28} {'batch':>6} {'ticks/s':>12} {'/ goal':>8} {'/ peer':>8}")
    peer = None
    for name, batch, make, measure in ROWS:
        probe = measure(make(), max(10, 2000 // batch))
        steps = max(10, int(args.seconds * probe / batch))
        rate = best_of(measure, make, steps, args.repeats)
        goal = SINGLE_GOAL if batch == 1 else BATCHED_GOAL
        if "peer" in name:
            peer = rate
        versus_peer = f"{rate / peer:8.1f}" if peer and name.startswith("native") else f"{'-':>8}"
        print(f"{name:<28} {batch:>6} {rate:12,.0f} {rate / goal:8.2f} {versus_peer}")
    for batch in (1, 50):
        probe = engine_rate(batch, 200)
        steps = max(10, int(args.seconds * probe / batch))
        rate = max(engine_rate(batch, steps) for _ in range(args.repeats))
        goal = SINGLE_GOAL if batch == 1 else BATCHED_GOAL
        print(f"{'engine only (ceiling)':<28} {batch:>6} {rate:12,.0f} {rate / goal:8.2f} {'-':>8}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="rough length of one timing")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--batches", type=int, default=5, help="learners' batches per mode")
    parser.add_argument("--learners-only", action="store_true", help="only the learners' case")
    args = parser.parse_args()
    if not args.learners_only:
        throughput(args)
    learners_case(args.batches, args.repeats)


if __name__ == "__main__":
    main()
