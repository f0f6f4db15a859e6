"""PolicyBoost's speed on the authors' experiments, and its learning curve against the optimum.

Part 1, speed: the authors' runs, 100 iterations × 50 trajectories on Mountain Car and
Acrobot (horizon 2000) and 100 × 30 on Corridor World (horizon 200), under their protocol
(``fixed_start=True``: one start state per run). Printed: wall time, env steps, the time
per iteration split into sampling / labels / fit, and the ratio to the authors' Java +
WEKA implementation (about 53 s, 47 s and 7 s for these runs on a machine like this one:
anchors quoted from the project's issue, not measured here). Each run is made twice, on
a vector env in DISABLED autoreset mode (what the learners build: finished rows are
frozen) and in NEXT_STEP mode (finished rows keep being simulated until the slowest
row ends), with the ratio: on the deterministic domains from one fixed start both
modes learn the same policy, so the ratio is the cost of the finished rows alone.

Part 2, policy-evaluation cost: one batch step (Ψ for 50 states × all actions, one
LightGBM call) against the number of trees in the potential.

Part 3, learning curve: mean steps of the sampled trajectories at iterations 10, 20, 50
and 100, median over seeds, under the paper's protocol (a fresh start state every
episode), next to the computed optimum of ``pb_envs.reference``; for Mountain Car both
baselines of Eq. 6, the plain mean (the default) and the importance-weighted mean. The
"greedy" column runs each final policy deterministically (``protocol.md``'s headline
evaluation) from the optimum's own 200 start states (``make_vec(id, num_envs=200)``
reset with seed 0, as ``benchmarks/optimal_steps.py`` draws them), so that its ratio to
the optimum compares the same starts.

    python benchmarks/policyboost_speed.py [--seeds 5] [--iterations 100] [--skip-curve]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode

import pb_envs  # noqa: F401  (registers the env ids)
from agents import PolicyBoost
from agents.episodes import run_episodes
from pb_envs.reference import optimal_steps

AUTHORS = {  # env id: (trajectories per iteration, seconds of the authors' Java + WEKA run)
    "MountainCar-PB-v0": (50, 53.0),
    "Acrobot-PB-v0": (50, 47.0),
    "CorridorWorld-PB-v0": (30, 7.0),
}
CURVE_POINTS = (10, 20, 50, 100)


def speed(
    env_id: str, m: int, iterations: int, seed: int, mode: AutoresetMode
) -> tuple[PolicyBoost, list]:
    env = gym.make_vec(env_id, num_envs=m, fixed_start=True, autoreset_mode=mode)
    learner = PolicyBoost(n_trajectories=m)
    history = learner.learn(env, iterations, seed)
    return learner, history


def evaluation_cost(learner: PolicyBoost, env_id: str, tree_counts: tuple[int, ...]) -> dict:
    states = gym.make_vec(env_id, num_envs=50).reset(seed=0)[0]
    costs = {}
    for trees in tree_counts:
        if trees > learner.potential.n_trees:
            continue
        repeats = 200
        clock = time.perf_counter()
        for _ in range(repeats):
            learner.potential.increment(states, since=0, until=trees)
        costs[trees] = (time.perf_counter() - clock) / repeats * 1e6
    return costs


def greedy_steps(learner: PolicyBoost, env_id: str) -> float:
    """Mean steps of the greedy policy from the optimum's 200 start states."""
    env = gym.make_vec(env_id, num_envs=200)
    greedy = run_episodes(
        env, lambda obs, rows: (learner.act(obs, deterministic=True), None, None), 200, seed=0
    )
    return float(np.mean([t.headline for t in greedy]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--skip-curve", action="store_true")
    args = parser.parse_args()

    print("PolicyBoost, paper defaults (η=1, ε=0, depth 100, pools 10/10), authors' protocol")
    print(
        f"{'env':<22}{'mode':>10}{'m':>4}{'iters':>6}{'wall s':>9}{'env steps':>12}"
        f"{'sample s':>10}{'labels s':>10}{'fit s':>8}{'final':>8}{'authors s':>11}"
        f"{'speed-up':>10}{'vs NEXT':>9}"
    )
    learners, histories = {}, {}
    for env_id, (m, authors_seconds) in AUTHORS.items():
        walls = {}
        for mode in (AutoresetMode.NEXT_STEP, AutoresetMode.DISABLED):
            learner, history = speed(env_id, m, args.iterations, seed=0, mode=mode)
            learners[env_id], histories[env_id] = learner, history
            walls[mode] = wall = history[-1].wall_time
            print(
                f"{env_id:<22}{mode.value:>10}{m:>4}{len(history):>6}{wall:>9.2f}"
                f"{history[-1].env_steps:>12,}"
                f"{sum(r.time_sampling for r in history):>10.2f}"
                f"{sum(r.time_labels for r in history):>10.2f}"
                f"{sum(r.time_fit for r in history):>8.2f}{history[-1].mean_steps:>8.1f}"
                f"{authors_seconds:>11.1f}{authors_seconds / wall:>9.1f}x"
                f"{walls[AutoresetMode.NEXT_STEP] / wall:>8.2f}x"
            )

    print("\nPolicy evaluation: one batch step, 50 states × all actions, µs per call")
    tree_counts = (1, 10, 25, 50, 100)
    print(f"{'env':<22}" + "".join(f"{f'{k} trees':>12}" for k in tree_counts))
    for env_id, learner in learners.items():
        costs = evaluation_cost(learner, env_id, tree_counts)
        cells = "".join(f"{costs[k]:>12.1f}" if k in costs else f"{'-':>12}" for k in tree_counts)
        print(f"{env_id:<22}{cells}")

    print(
        "\nThe same runs' training curves (mean steps of the sampled trajectories); the "
        "authors' code reached about 164 steps on Mountain Car by iteration 12 and about 102 "
        "on Acrobot by iteration 20 under this protocol"
    )
    fixed_points = [k for k in (5, 12, 20, 50, 100) if k <= args.iterations]
    print(f"{'env':<22}" + "".join(f"{f'it {k}':>9}" for k in fixed_points))
    for env_id, history in histories.items():
        print(f"{env_id:<22}" + "".join(f"{history[k - 1].mean_steps:>9.1f}" for k in fixed_points))

    if args.skip_curve:
        return
    print(
        f"\nLearning curve, paper protocol (fresh starts), median over {args.seeds} seeds "
        "of the mean steps of the m sampled trajectories"
    )
    points = [k for k in CURVE_POINTS if k <= args.iterations]
    print(
        f"{'env (baseline)':<22}" + "".join(f"{f'it {k}':>9}" for k in points)
        + f"{'optimum':>10}{'ratio':>8}{'greedy':>9}{'ratio':>8}{'wall s':>9}"
    )
    runs = [(env_id, m, "mean") for env_id, (m, _) in AUTHORS.items()]
    runs.append(("MountainCar-PB-v0", 50, "importance"))
    for env_id, m, baseline in runs:
        curves, greedy, clock = [], [], time.perf_counter()
        for seed in range(args.seeds):
            learner = PolicyBoost(n_trajectories=m, baseline=baseline)
            history = learner.learn(env_id, args.iterations, seed)
            curves.append([history[k - 1].mean_steps for k in points])
            greedy.append(greedy_steps(learner, env_id))
        median = np.median(np.array(curves), axis=0)
        median_greedy = float(np.median(greedy))
        optimum = optimal_steps(env_id)["mean"]
        label = env_id if baseline == "mean" else f"{env_id} (IW)"
        print(
            f"{label:<22}" + "".join(f"{v:>9.1f}" for v in median)
            + f"{optimum:>10.1f}{median[-1] / optimum:>7.2f}x"
            + f"{median_greedy:>9.1f}{median_greedy / optimum:>7.2f}x"
            + f"{time.perf_counter() - clock:>9.1f}"
        )


if __name__ == "__main__":
    main()
