"""Helicopter Hover: env speed, and the learners' hovering curves next to the hover controller.

Part 1 (always), speed.

The single env via ``gym.make`` (wrappers included) and unwrapped, and the vector env at
batch 1, 50 and 1000, under the hover controller (``agents.reference``, every episode
runs to the horizon) or under actions ~ U(-1, 1) (every episode crashes within a few
steps, so resets weigh in). The actions are made before the clock starts: the hover
controller's are recorded in an untimed run with the same seed and replayed, which
reproduces that run exactly (the env is deterministic given its seed), so the clock
measures the env alone; a timing longer than an episode replays it again from a reset
(off the clock). The ratio is the per-row steps/s over the unwrapped single
env's under the same policy, measured in the same run; the goals are 200,000 steps/s
batched and 30 times the single env's per-row rate at batch 50. Each figure is the best
of ``--repeats`` timings, the variants taking turns, after an untimed warm-up (the numba
kernels compile, or load from numba's cache, at their first call).

Part 2 (``--curves``), learning: each learner configuration of :data:`LEARNERS`
(PolicyBoost's three named configurations, NPPG, REINFORCE and Sarsa(λ) tuned for the
helicopter; LSPI is not run, the memory it would need is printed), m = 50, paper
protocol, for ``--seeds`` seeds: the mean hovering steps of the sampled trajectories per
iteration, up to ``--iterations`` or until the run has used
``--minutes`` of wall time (the issue's "100 iterations or what fits in 30 minutes"),
and the wall time; next to the hover controller's mean over 20 episodes, run in the same
process. Runs go to ``--workers`` processes; each finished run is a line of the JSONL file
``--out``, and runs already there are not run again, so a killed run resumes.

    python benchmarks/helicopter.py [--seconds 1.0] [--repeats 3]
    python benchmarks/helicopter.py --curves [--seeds 3] [--iterations 100] [--minutes 30]
        [--workers 2] [--out helicopter_curves.jsonl]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode

import agents
import pb_envs
from agents.episodes import run_episodes
from agents.lspi import MAX_SYSTEM_SIZE
from agents.reference import HelicopterHoverPolicy
from pb_envs.helicopter import HORIZON

from budget import budgeted_curve

ENV_ID = pb_envs.HELICOPTER_ID
BATCHES = (1, 50, 1000)
POLICIES = ("hover", "random")
GOAL_BATCHED = 200_000
GOAL_RATIO_AT_50 = 30.0
SEED = 0


def vector_actions(policy: str, num_envs: int, steps: int) -> np.ndarray:
    """``(steps, num_envs, 4)`` actions: random ones, or the hover controller's on a vector
    env reset with :data:`SEED` (``steps`` below the horizon: no episode ends under it)."""
    if policy == "random":
        return np.random.default_rng(SEED).uniform(-1.0, 1.0, size=(steps, num_envs, 4))
    env = gym.make_vec(ENV_ID, num_envs=num_envs)
    controller = HelicopterHoverPolicy(env)
    observations, _ = env.reset(seed=SEED)
    actions = np.empty((steps, num_envs, 4))
    for step in range(steps):
        actions[step] = controller.act(observations)
        observations, _, terminated, truncated, _ = env.step(actions[step])
        if (terminated | truncated).any():
            raise RuntimeError("the hover run ended an episode: the replay would not match it")
    env.close()
    return actions


def single_seconds(env: gym.Env, actions: np.ndarray) -> float:
    """Seconds a single env takes to replay ``actions`` ``(steps, 1, 4)`` from a reset with
    :data:`SEED` (a reset after every episode's end, on the clock)."""
    rows = list(actions[:, 0])
    env.reset(seed=SEED)
    began = time.perf_counter()
    for action in rows:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return time.perf_counter() - began


def vector_seconds(env: gym.vector.VectorEnv, actions: np.ndarray) -> float:
    """Seconds a vector env takes to replay ``actions`` from a reset with :data:`SEED`."""
    env.reset(seed=SEED)
    began = time.perf_counter()
    for row in actions:
        env.step(row)
    return time.perf_counter() - began


def rate(measure: Callable, env, actions: np.ndarray, passes: int) -> float:
    """Per-row steps per second of ``passes`` replays of ``actions``."""
    seconds = sum(measure(env, actions) for _ in range(passes))
    return passes * actions.shape[0] * actions.shape[1] / seconds


def sized_run(
    measure: Callable, make: Callable, policy: str, batch: int, seconds: float
) -> tuple[np.ndarray, int]:
    """The actions and the number of their replays for a timing of about ``seconds``, after
    a warm-up and a probe that sizes it."""
    rate(measure, make(), vector_actions(policy, batch, 10), 1)
    probe = rate(measure, make(), vector_actions(policy, batch, max(10, 2000 // batch)), 1)
    steps = max(10, int(seconds * probe / batch))
    length = min(steps, HORIZON - 1)
    return vector_actions(policy, batch, length), -(-steps // length)


def throughput_table(seconds: float, repeats: int) -> None:
    """The table of the module docstring, with the goals checked at the end."""
    variants = [
        ("single unwrapped", lambda: gym.make(ENV_ID).unwrapped, single_seconds, 1),
        ("single gym.make", lambda: gym.make(ENV_ID), single_seconds, 1),
    ] + [
        (f"vector batch {n}", lambda n=n: gym.make_vec(ENV_ID, num_envs=n), vector_seconds, n)
        for n in BATCHES
    ]
    print(f"{'policy':<8} {'variant':<20} {'steps/s (per row)':>18} {'ratio':>8}")
    verdicts = []
    for policy in POLICIES:
        runs = {
            name: sized_run(measure, make, policy, batch, seconds)
            for name, make, measure, batch in variants
        }
        # The variants take turns within each repeat, so that a slower spell of the
        # machine weighs on all of them rather than on one.
        rates = dict.fromkeys(runs, 0.0)
        for _ in range(repeats):
            for name, make, measure, _batch in variants:
                rates[name] = max(rates[name], rate(measure, make(), *runs[name]))
        for name in rates:
            ratio = rates[name] / rates["single unwrapped"]
            print(f"{policy:<8} {name:<20} {rates[name]:18,.0f} {ratio:8.1f}")
        batched = max(rates[f"vector batch {n}"] for n in BATCHES)
        at_50 = rates["vector batch 50"] / rates["single unwrapped"]
        verdicts.append(
            f"{policy}: best batched {batched:,.0f} steps/s (goal {GOAL_BATCHED:,}: "
            f"{'met' if batched >= GOAL_BATCHED else 'missed'}); batch 50 at {at_50:.1f}x "
            f"the single env (goal {GOAL_RATIO_AT_50:.0f}x: "
            f"{'met' if at_50 >= GOAL_RATIO_AT_50 else 'missed'})"
        )
    print("\n" + "\n".join(verdicts))


LEARNERS = {  # label: (learner, named configuration)
    "policyboost default": ("policyboost", "default"),
    "policyboost authors": ("policyboost", "authors"),
    "policyboost paper": ("policyboost", "paper"),
    "nppg tuned": ("nppg", "tuned"),
    "reinforce tuned": ("reinforce", "tuned"),
    "sarsa tuned": ("sarsa", "tuned"),
}
CURVE = (1, 5, 10, 15, 20, 30, 50, 75, 100, 150, 200, 300)


def learning_run(label: str, seed: int, iterations: int, minutes: float) -> dict:
    """One learner configuration for one seed: its curve, the iterations run, wall time."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    name, config = LEARNERS[label]
    learner = agents.make(name, config=config, env_id=ENV_ID)
    curve, seconds = budgeted_curve(learner, ENV_ID, iterations, seed, minutes)
    return {"label": label, "seed": seed, "seconds": seconds, "curve": curve}


def controller_steps(episodes: int = 20) -> float:
    """The hover controller's mean hovering steps over ``episodes`` noisy episodes."""
    env = gym.make_vec(ENV_ID, num_envs=episodes, autoreset_mode=AutoresetMode.DISABLED)
    controller = HelicopterHoverPolicy(env)
    trajectories = run_episodes(
        env, lambda states, rows: (controller.act(states), None, None), episodes, seed=SEED
    )
    return float(np.mean([t.headline for t in trajectories]))


def lspi_memory(n_actions: int = 9) -> list[str]:
    """What LSPI would need on the helicopter (the paper left it out: "requires too large
    memory"): its LSTDQ matrix A over (order + 1)^12 Fourier features × ``n_actions``."""
    lines = []
    for order in (1, 2, 3):
        size = (order + 1) ** 12 * n_actions
        lines.append(
            f"  order {order}: {size:,} × {size:,} float64 = {8 * size**2 / 2**30:,.1f} GiB "
            f"({'within' if size <= MAX_SYSTEM_SIZE else 'over'} LSPI's limit of "
            f"{MAX_SYSTEM_SIZE:,})"
        )
    return lines


def curves_table(seeds: int, iterations: int, minutes: float, workers: int, out: str) -> None:
    """Part 2 of the module docstring: run what ``out`` lacks, then print the table."""
    done = []
    if os.path.exists(out):
        with open(out) as lines:
            done = [json.loads(line) for line in lines if line.strip()]
    have = {(r["label"], r["seed"]) for r in done}
    todo = [
        (label, seed) for label in LEARNERS for seed in range(seeds) if (label, seed) not in have
    ]
    with ProcessPoolExecutor(workers) as pool:
        futures = [
            pool.submit(learning_run, label, seed, iterations, minutes) for label, seed in todo
        ]
        for future in as_completed(futures):
            result = future.result()
            done.append(result)
            with open(out, "a") as lines:
                lines.write(json.dumps(result) + "\n")
            print(f"done: {result['label']} seed {result['seed']} "
                  f"({len(result['curve'])} iterations, {result['seconds']:.0f} s)", flush=True)
    points = [i for i in CURVE if i <= iterations]
    print(f"\nmean hovering steps of the sampled trajectories, median over seeds (m = 50; "
          f"the hover controller: {controller_steps():.0f})")
    print(f"{'learner':<22}" + "".join(f"{'it ' + str(i):>9}" for i in points)
          + f"{'s/run':>8}{'best':>8}")
    for label in LEARNERS:
        runs = [r for r in done if r["label"] == label and r["seed"] < seeds]
        if not runs:
            continue
        cells = []
        for i in points:
            values = [r["curve"][i - 1] for r in runs if len(r["curve"]) >= i]
            cells.append(f"{np.median(values):9.0f}" if len(values) == len(runs) else f"{'-':>9}")
        seconds = np.median([r["seconds"] for r in runs])
        best = np.median([max(r["curve"]) for r in runs])
        print(f"{label:<22}" + "".join(cells) + f"{seconds:8.0f}{best:8.0f}")
    print("\nLSPI (not run) would need, over the nine actions of Sarsa(λ)'s action set:")
    print("\n".join(lspi_memory()))
    print("\nper seed, at the last iteration run (iterations in brackets):")
    for label in LEARNERS:
        runs = sorted((r for r in done if r["label"] == label), key=lambda r: r["seed"])
        print(f"  {label:<22}" + "  ".join(
            f"{r['curve'][-1]:.0f} ({len(r['curve'])})" for r in runs))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="rough length of one timing")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--curves", action="store_true", help="run part 2, the learners")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--minutes", type=float, default=30.0, help="wall-time budget per run")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", default="helicopter_curves.jsonl")
    args = parser.parse_args()
    if args.curves:
        curves_table(args.seeds, args.iterations, args.minutes, args.workers, args.out)
    else:
        throughput_table(args.seconds, args.repeats)


if __name__ == "__main__":
    main()
