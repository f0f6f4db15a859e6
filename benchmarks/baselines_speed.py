"""The paper's baselines against PolicyBoost: time per iteration and mean steps reached.

For Mountain Car and Acrobot (horizon 2000), each learner of section 4.2 runs
``--iterations`` iterations of m = 50 trajectories (Sarsa(λ): 50 episodes per
iteration) under the paper's protocol (a fresh start state every episode), with its
defaults (NPPG: its named per-domain configuration of ``agents/configs/nppg.toml``).
Printed per learner: seconds per iteration (wall time / iterations) and its ratio to
PolicyBoost's, measured in the same run, and the mean steps of the last iteration's
trajectories, each the median over ``--seeds`` seeds, next to the computed optimum of
``pb_envs.reference``.

    python benchmarks/baselines_speed.py [--seeds 5] [--iterations 100]
        [--envs MountainCar-PB-v0 Acrobot-PB-v0] [--learners policyboost nppg ...]
"""

from __future__ import annotations

import argparse

import numpy as np

import agents
import pb_envs  # noqa: F401  (registers the env ids)
from agents.configs import available, named_params
from pb_envs.reference import optimal_steps

ENVS = ("MountainCar-PB-v0", "Acrobot-PB-v0")
LEARNERS = ("policyboost", "nppg", "reinforce", "sarsa", "lspi")
M = 50


def run(learner: str, env_id: str, iterations: int, seed: int) -> tuple[float, float]:
    params = named_params(learner, "tuned", env_id) if "tuned" in available(learner) else {}
    history = agents.make(learner, n_trajectories=M, **params).learn(env_id, iterations, seed)
    return history[-1].wall_time / iterations, history[-1].mean_steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--envs", nargs="+", default=list(ENVS))
    parser.add_argument("--learners", nargs="+", default=list(LEARNERS))
    args = parser.parse_args()
    print(f"m = {M}, {args.iterations} iterations, median over {args.seeds} seeds, paper protocol")
    for env_id in args.envs:
        optimum = optimal_steps(env_id)["mean"]
        print(f"\n{env_id}  (optimum {optimum:.1f} steps)")
        print(f"{'learner':<12} {'s/iteration':>12} {'× PolicyBoost':>14} "
              f"{'mean steps':>11} {'× optimum':>10}")
        reference_time = None
        for learner in args.learners:
            results = [run(learner, env_id, args.iterations, s) for s in range(args.seeds)]
            seconds = float(np.median([r[0] for r in results]))
            steps = float(np.median([r[1] for r in results]))
            if learner == "policyboost":
                reference_time = seconds
            ratio = f"{seconds / reference_time:14.2f}" if reference_time else f"{'-':>14}"
            print(f"{learner:<12} {seconds:12.2f} {ratio} {steps:11.1f} {steps / optimum:10.2f}",
                  flush=True)


if __name__ == "__main__":
    main()
