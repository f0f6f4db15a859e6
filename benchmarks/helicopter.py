"""Helicopter Hover: env steps per second of the single env and of the native vector env.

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

    python benchmarks/helicopter.py [--seconds 1.0] [--repeats 3]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import pb_envs
from agents.reference import HelicopterHoverPolicy
from pb_envs.helicopter import HORIZON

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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="rough length of one timing")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    throughput_table(args.seconds, args.repeats)


if __name__ == "__main__":
    main()
