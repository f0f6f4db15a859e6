"""Env steps per second: our classic envs against Gymnasium's own, measured in the same run.

For Mountain Car and Acrobot: Gymnasium's ``MountainCar-v0`` and ``Acrobot-v1`` (via
``gym.make``, the peer), our single env via ``gym.make`` (wrappers included) and
unwrapped, and our native vector env at batch 1, 50 and 1000. Corridor World has no
Gymnasium peer and is measured alone. Actions are drawn before the clock starts. The
ratio is ours per-env steps/s over Gymnasium's single-env steps/s. Each figure is the
best of ``--repeats`` timings. Each variant first runs a few untimed steps: our
transitions are numba kernels, compiled (or loaded from numba's cache) at their first
call, and that one-off cost is not a stepping rate.

    python benchmarks/env_throughput.py [--seconds 1.0] [--repeats 3]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import pb_envs  # noqa: F401  (registers the ids)

PEERS = {
    "MountainCar-PB-v0": "MountainCar-v0",
    "Acrobot-PB-v0": "Acrobot-v1",
    "CorridorWorld-PB-v0": None,
}
BATCHES = (1, 50, 1000)


def single_rate(env: gym.Env, steps: int) -> float:
    """Steps per second of a single env under random actions (resets included)."""
    actions = np.random.default_rng(0).integers(0, env.action_space.n, size=steps).tolist()
    env.reset(seed=0)
    began = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - began)


def vector_rate(env: gym.vector.VectorEnv, steps: int) -> float:
    """Per-env steps per second (rows × steps / s) of a vector env under random actions."""
    actions = np.random.default_rng(0).integers(
        0, env.single_action_space.n, size=(steps, env.num_envs)
    )
    env.reset(seed=0)
    began = time.perf_counter()
    for row in actions:
        env.step(row)
    return steps * env.num_envs / (time.perf_counter() - began)


def best_of(measure, make, steps: int, repeats: int) -> float:
    rates = []
    for _ in range(repeats):
        env = make()
        rates.append(measure(env, steps))
        env.close()
    return max(rates)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="rough length of one timing")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"{'env':<20} {'variant':<24} {'steps/s (per env)':>18} {'ratio':>8}")
    for env_id, peer_id in PEERS.items():
        rows = []
        if peer_id is not None:
            rows.append((f"gymnasium {peer_id}", lambda p=peer_id: gym.make(p), single_rate, 1))
        rows += [
            ("ours gym.make", lambda e=env_id: gym.make(e), single_rate, 1),
            ("ours unwrapped", lambda e=env_id: gym.make(e).unwrapped, single_rate, 1),
        ]
        rows += [
            (
                f"ours vector batch {n}",
                lambda e=env_id, n=n: gym.make_vec(e, num_envs=n),
                vector_rate,
                n,
            )
            for n in BATCHES
        ]
        peer_rate = None
        for name, make, measure, batch in rows:
            measure(make(), 10)
            # A short probe sizes the timed run to about --seconds.
            probe = measure(make(), max(10, 2000 // batch))
            steps = max(10, int(args.seconds * probe / batch))
            rate = best_of(measure, make, steps, args.repeats)
            if peer_rate is None and peer_id is not None:
                peer_rate = rate
            ratio = f"{rate / peer_rate:8.1f}" if peer_rate else f"{'-':>8}"
            print(f"{env_id:<20} {name:<24} {rate:18,.0f} {ratio}")


if __name__ == "__main__":
    main()
