"""Env steps per second: our classic envs against Gymnasium's own, measured in the same run.

For Mountain Car and Acrobot: Gymnasium's ``MountainCar-v0`` and ``Acrobot-v1`` (via
``gym.make``, the peer), our single env via ``gym.make`` (wrappers included) and
unwrapped, and our native vector env at batch 1, 50 and 1000. Corridor World has no
Gymnasium peer and is measured alone. Actions are drawn before the clock starts. The
ratio is ours per-env steps/s over Gymnasium's single-env steps/s. Each figure is the
best of ``--repeats`` timings. Each variant first runs a few untimed steps: our
transitions are numba kernels, compiled (or loaded from numba's cache) at their first
call, and that one-off cost is not a stepping rate.

A second table compares the vector env's autoreset modes at batch 50, in vector steps
per second (one step of all 50 rows): NEXT_STEP as above, and DISABLED with 0, 25 and
49 of the 50 rows frozen (their episodes ended; the learners' sampler runs a batch this
way). The rows are frozen as a sampler's are: every row runs to the end of its episode,
then a masked reset restarts all but the frozen ones; the timed steps stop before the
restarted rows reach the horizon. "rows simulated" is the mean number of rows a
DISABLED step simulated (read off the episode clocks, which stop for a frozen row); a
row that ends within the timed steps (a goal reached) freezes too. NEXT_STEP simulates
every row but those restarting. The ratio is over NEXT_STEP's steps/s.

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
AUTORESET_BATCH = 50
FROZEN_ROWS = (0, 25, 49)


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


def disabled_rate(env: gym.vector.VectorEnv, steps: int, frozen: int) -> tuple[float, float]:
    """Vector steps per second of a DISABLED vector env with ``frozen`` rows frozen, and the
    mean number of rows simulated per step (module docstring)."""
    n, horizon = env.num_envs, env.max_episode_steps
    rng = np.random.default_rng(0)
    restarted = np.arange(n) >= frozen
    env.reset(seed=0)
    seconds = 0.0
    timed = simulated = 0
    while timed < steps:
        if frozen:
            for actions in rng.integers(0, env.single_action_space.n, size=(horizon, n)):
                env.step(actions)
            env.reset(options={"reset_mask": restarted})
        else:
            env.reset()
        length = min(steps - timed, horizon - 1)
        chunk = rng.integers(0, env.single_action_space.n, size=(length, n))
        clocks = env.steps.copy()
        began = time.perf_counter()
        for actions in chunk:
            env.step(actions)
        seconds += time.perf_counter() - began
        timed += len(chunk)
        # A frozen row's clock stops: the clocks count the rows each step simulated.
        simulated += int((env.steps - clocks).sum())
    return timed / seconds, simulated / timed


def best_of(measure, make, steps: int, repeats: int) -> float:
    rates = []
    for _ in range(repeats):
        env = make()
        rates.append(measure(env, steps))
        env.close()
    return max(rates)


def autoreset_table(seconds: float, repeats: int) -> None:
    """The second table of the module docstring."""
    print(
        f"\nautoreset modes at batch {AUTORESET_BATCH}: vector steps/s (all rows), "
        "ratio to NEXT_STEP"
    )
    print(f"{'env':<20} {'mode':<24} {'rows simulated':>14} {'steps/s':>12} {'ratio':>8}")
    for env_id in PEERS:
        def make(mode, e=env_id):
            return gym.make_vec(e, num_envs=AUTORESET_BATCH, autoreset_mode=mode)

        vector_rate(make("NextStep"), 10)
        for frozen in FROZEN_ROWS:
            disabled_rate(make("Disabled"), 10, frozen)
        probe = vector_rate(make("NextStep"), 200) / AUTORESET_BATCH
        steps = max(10, int(seconds * probe))
        # The variants take turns within each repeat, so that a slower spell of the
        # machine weighs on all of them rather than on one.
        next_step, disabled = 0.0, {frozen: (0.0, 0.0) for frozen in FROZEN_ROWS}
        for _ in range(repeats):
            next_step = max(next_step, vector_rate(make("NextStep"), steps) / AUTORESET_BATCH)
            for frozen in FROZEN_ROWS:
                run = disabled_rate(make("Disabled"), steps, frozen)
                disabled[frozen] = max(disabled[frozen], run)
        print(f"{env_id:<20} {'NEXT_STEP':<24} {'-':>14} {next_step:12,.0f} {1.0:8.2f}")
        for frozen, (rate, rows) in disabled.items():
            name = f"DISABLED, {frozen} frozen"
            print(f"{env_id:<20} {name:<24} {rows:14.1f} {rate:12,.0f} {rate / next_step:8.2f}")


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
    autoreset_table(args.seconds, args.repeats)


if __name__ == "__main__":
    main()
