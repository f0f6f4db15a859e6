"""The paper's baselines against PolicyBoost: time per iteration and mean steps reached.

Part 1. On Corridor World, Mountain Car and Acrobot each learner of section 4.2 runs
``--iterations`` iterations of m = 50 trajectories (Sarsa(λ): 50 episodes per
iteration) under the paper's protocol (a fresh start state every episode), with its
named configuration where it has one (``CONFIGS``: PolicyBoost's ``default``, NPPG's
per-domain ``tuned``), else its defaults. Printed per learner: seconds per iteration
(wall time / iterations) and its ratio to PolicyBoost's, measured in the same run, the
mean steps of the last iteration's trajectories, and the greedy policy's mean steps from
the optimum's 200 start states (as ``benchmarks/policyboost_study.py``), each the median
over ``--seeds`` seeds and as a ratio to the computed optimum of ``pb_envs.reference``.

Part 2 (``--nppg-authors``). NPPG's ``authors`` configuration on the authors'
experiments (one fixed start, 100 iterations; m = 30 on Corridor World, 50 elsewhere),
one run each, next to their Java NPPG's curve on this kind of machine (quoted from the
project's issue): Corridor 27 steps by iteration 13; Mountain Car about 290 at 30 and
223 at 100; Acrobot about 270 at 50 and 232 at 100.

    python benchmarks/baselines_speed.py [--seeds 5] [--iterations 100]
        [--envs ...] [--learners policyboost nppg ...] [--nppg-authors]
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode

import agents
import pb_envs  # noqa: F401  (registers the env ids)
from pb_envs.reference import optimal_steps

from policyboost_study import greedy_steps  # the sibling script's greedy evaluation

ENVS = ("CorridorWorld-PB-v0", "MountainCar-PB-v0", "Acrobot-PB-v0")
LEARNERS = ("policyboost", "nppg", "reinforce", "sarsa", "lspi")
CONFIGS = {"policyboost": "default", "nppg": "tuned"}
M = 50
NPPG_ANCHORS = {  # env id: (m, {iteration: the authors' Java NPPG's mean steps})
    "CorridorWorld-PB-v0": (30, {13: 27}),
    "MountainCar-PB-v0": (50, {30: 290, 100: 223}),
    "Acrobot-PB-v0": (50, {50: 270, 100: 232}),
}


def run(learner: str, env_id: str, iterations: int, seed: int) -> tuple[float, float, float]:
    made = agents.make(learner, config=CONFIGS.get(learner), env_id=env_id, n_trajectories=M)
    history = made.learn(env_id, iterations, seed)
    return history[-1].wall_time / iterations, history[-1].mean_steps, greedy_steps(made, env_id)


def nppg_authors() -> None:
    print("\nNPPG, authors' configuration and experiments (fixed start, seed 0)")
    points = (10, 13, 20, 30, 50, 100)
    print(f"{'env':<22}" + "".join(f"{f'it {k}':>8}" for k in points) + "   Java NPPG")
    for env_id, (m, anchors) in NPPG_ANCHORS.items():
        env = gym.make_vec(
            env_id, num_envs=m, fixed_start=True, autoreset_mode=AutoresetMode.DISABLED
        )
        learner = agents.make("nppg", config="authors", env_id=env_id)
        history = learner.learn(env, 100, seed=0)
        java = ", ".join(f"{v} at {k}" for k, v in anchors.items())
        print(f"{env_id:<22}" + "".join(f"{history[k - 1].mean_steps:>8.1f}" for k in points)
              + f"   {java}", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--envs", nargs="+", default=list(ENVS))
    parser.add_argument("--learners", nargs="+", default=list(LEARNERS))
    parser.add_argument("--nppg-authors", action="store_true")
    args = parser.parse_args()
    print(f"m = {M}, {args.iterations} iterations, median over {args.seeds} seeds, paper protocol")
    for env_id in args.envs:
        optimum = optimal_steps(env_id)["mean"]
        print(f"\n{env_id}  (optimum {optimum:.1f} steps)")
        print(f"{'learner':<12} {'s/iteration':>12} {'× PolicyBoost':>14} "
              f"{'mean steps':>11} {'× optimum':>10} {'greedy':>8} {'× optimum':>10}")
        reference_time = None
        for learner in args.learners:
            results = [run(learner, env_id, args.iterations, s) for s in range(args.seeds)]
            seconds, steps, greedy = (float(np.median([r[k] for r in results])) for k in range(3))
            if learner == "policyboost":
                reference_time = seconds
            ratio = f"{seconds / reference_time:14.2f}" if reference_time else f"{'-':>14}"
            print(f"{learner:<12} {seconds:12.2f} {ratio} {steps:11.1f} {steps / optimum:10.2f}"
                  f" {greedy:8.1f} {greedy / optimum:10.2f}", flush=True)
    if args.nppg_authors:
        nppg_authors()


if __name__ == "__main__":
    main()
