"""PolicyBoost on the authors' three experiments: wall time against their Java, and the
training curves next to the anchors their code reached.

The experiments are the authors' (``fixed_start=True``: one start state per run, drawn
from the seed): 100 iterations × 50 trajectories on Mountain Car and Acrobot (horizon
2000), 100 × 30 on Corridor World (horizon 200), on a DISABLED-autoreset vector env
(what the learners build). Each of the named configurations ``--configs`` of
``agents/configs/policyboost.toml`` (paper, authors and default unless told) runs each
experiment for ``--seeds`` seeds.

Part 1, speed (seed 0, the fastest of ``--repeats`` identical runs: on this machine two
back-to-back runs differ by up to 2x): wall time, env steps, the split sampling / labels /
fit, and the ratio to the authors' Java + WEKA run, measured back to back on a machine
like this one (61.3 s, 24.5 s and 1.2 s, quoted from the project's issue, not measured
here); the per-iteration fixed cost is the time of an iteration minus its sampling,
split into labels and fit.

Part 2, the training curves: the mean steps of the sampled trajectories at iterations 5,
10, 12, 15, 20, 50 and 100, the median over the seeds, next to the authors' anchors
(their code, unseeded, one run each: Mountain Car 164 by iteration 13, and 270 at 13 /
202 at 100 in another run; Acrobot 102 by 19 and 96 by 13; Corridor World about 22-24 by
9-13). The goals: the ``authors`` configuration at or under 200 steps by iteration 15
(Mountain Car), 150 by 20 (Acrobot) and 26 by 10 (Corridor World). Single runs of theirs
are no median: rebuilt on this machine and run seeded, their code misses all three goals
in the median (``agents/configs/policyboost.toml`` gives the figures).

Part 3, policy evaluation cost: Ψ for 50 states × all actions against the number of
trees of the final potential.

Part 4, LightGBM's floor: one fit as the learner makes it (:func:`agents.potential.fit_one_tree`
with the default configuration's tree settings, no pruning) on random rows of each env's
width, the median of 20, and 100 such fits against the 10x goal's whole budget (the
Java run's seconds / 10): the part of the goal that no sampler can buy back.

    python benchmarks/policyboost_speed.py [--seeds 5] [--repeats 3]
        [--configs paper authors default]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode

import agents
import pb_envs  # noqa: F401  (registers the env ids)
from agents.configs import available
from agents.potential import TreePotential, fit_one_tree

EXPERIMENTS = {  # env id: (m, seconds of the authors' Java + WEKA run on this kind of machine)
    "MountainCar-PB-v0": (50, 61.3),
    "Acrobot-PB-v0": (50, 24.5),
    "CorridorWorld-PB-v0": (30, 1.2),
}
GOALS = {  # env id: (iteration, the most mean steps the authors' configuration may take by it)
    "MountainCar-PB-v0": (15, 200),
    "Acrobot-PB-v0": (20, 150),
    "CorridorWorld-PB-v0": (10, 26),
}
CLASSIC_CONFIGS = ["paper", "authors", "default"]
"""The configurations these experiments run by default (``action_features`` reads blocks
of features that the classic envs do not have)."""
CURVE = (5, 10, 12, 15, 20, 50, 100)
ITERATIONS = 100


def experiment_env(env_id: str) -> gym.vector.VectorEnv:
    """The authors' experiment on ``env_id``: m rows from one fixed start, DISABLED autoreset."""
    return gym.make_vec(
        env_id, num_envs=EXPERIMENTS[env_id][0], fixed_start=True,
        autoreset_mode=AutoresetMode.DISABLED,
    )


def experiment(config: str, env_id: str, seed: int) -> tuple[agents.Learner, list]:
    learner = agents.make("policyboost", config=config, n_trajectories=EXPERIMENTS[env_id][0])
    return learner, learner.learn(experiment_env(env_id), ITERATIONS, seed)


def evaluation_cost(learner: agents.Learner, env_id: str, tree_counts: tuple[int, ...]) -> dict:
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--configs", nargs="+", choices=available("policyboost"),
                        default=CLASSIC_CONFIGS)
    args = parser.parse_args()

    print(f"Part 1: the authors' experiments, seed 0, fixed start, 100 iterations, the "
          f"fastest of {args.repeats} runs")
    print(
        f"{'config':<9}{'env':<22}{'m':>4}{'wall s':>9}{'env steps':>12}{'sample s':>10}"
        f"{'labels s':>10}{'fit s':>8}{'ms/it fixed':>12}{'Java s':>8}{'speed-up':>10}"
    )
    curves: dict[tuple[str, str], list[list[float]]] = {}
    final_learners = {}
    for config in args.configs:
        for env_id, (m, java) in EXPERIMENTS.items():
            for seed in range(args.seeds):
                learner, history = experiment(config, env_id, seed)
                curves.setdefault((config, env_id), []).append(
                    [history[k - 1].mean_steps for k in CURVE]
                )
                if seed:
                    continue
                for _ in range(args.repeats - 1):
                    again = experiment(config, env_id, seed)
                    if again[1][-1].wall_time < history[-1].wall_time:
                        learner, history = again
                final_learners[(config, env_id)] = learner
                wall = history[-1].wall_time
                labels = sum(r.time_labels for r in history)
                fit = sum(r.time_fit for r in history)
                print(
                    f"{config:<9}{env_id:<22}{m:>4}{wall:>9.2f}{history[-1].env_steps:>12,}"
                    f"{sum(r.time_sampling for r in history):>10.2f}{labels:>10.2f}"
                    f"{fit:>8.2f}{(labels + fit) / ITERATIONS * 1e3:>12.2f}{java:>8.1f}"
                    f"{java / wall:>9.1f}x",
                    flush=True,
                )

    print(f"\nPart 2: training curves, mean steps of the sampled trajectories, median of "
          f"{args.seeds} seeds (goal: at or under the bound by its iteration)")
    print(f"{'config':<9}{'env':<22}" + "".join(f"{f'it {k}':>9}" for k in CURVE)
          + f"{'goal':>14}{'met':>6}")
    for (config, env_id), runs in curves.items():
        median = np.median(np.array(runs), axis=0)
        by, bound = GOALS[env_id]
        reached = median[CURVE.index(by)]
        print(f"{config:<9}{env_id:<22}" + "".join(f"{v:>9.1f}" for v in median)
              + f"{f'<= {bound} by {by}':>14}{'yes' if reached <= bound else 'no':>6}")

    print("\nPart 3: Ψ for 50 states × all actions (distinct states), µs per call")
    tree_counts = (1, 10, 25, 50, 100)
    print(f"{'config':<9}{'env':<22}" + "".join(f"{f'{k} trees':>12}" for k in tree_counts))
    for (config, env_id), learner in final_learners.items():
        costs = evaluation_cost(learner, env_id, tree_counts)
        cells = "".join(f"{costs[k]:>12.1f}" if k in costs else f"{'-':>12}" for k in tree_counts)
        print(f"{config:<9}{env_id:<22}{cells}")
    print_fit_floor()


def fit_floor(width: int, rows: int, noise: bool, repeats: int = 20) -> float:
    """Seconds of one learner fit on ``rows`` random rows of ``width`` state features
    and 3 actions, the median of ``repeats`` (module docstring, Part 4): labels that one
    split fits (the fixed cost of a fit), or noise (a tree of the most leaves)."""
    rng = np.random.default_rng(0)
    settings = {**agents.make("policyboost")._tree_settings(), "prune_fraction": 0.0}
    potential = TreePotential(3, **settings)
    inputs = potential.features(rng.random((rows, width)), rng.integers(0, 3, rows))
    labels = rng.normal(size=rows) if noise else np.where(inputs[:, 0] > 0.5, 1.0, -1.0)
    params = potential.tree_params(labels, 1.0, seed=0)
    times = []
    for _ in range(repeats):
        clock = time.perf_counter()
        fit_one_tree(inputs, labels, params, [inputs.shape[1] - 1])
        times.append(time.perf_counter() - clock)
    return float(np.median(times))


def print_fit_floor() -> None:
    print("\nPart 4: LightGBM's floor, ms per fit (median of 20) on labels one split fits "
          "and on noise, and 100 one-split fits against the 10x goal's budget (Java s / 10)")
    print(f"{'env':<22}{'rows':>8}{'one split':>11}{'noise':>9}{'100 fits s':>12}"
          f"{'budget s':>10}{'share':>8}")
    for env_id, (_, java) in EXPERIMENTS.items():
        width = gym.make(env_id).observation_space.shape[0]
        for rows in (1_000, 10_000):
            floor = fit_floor(width, rows, noise=False)
            noise = fit_floor(width, rows, noise=True)
            print(f"{env_id:<22}{rows:>8,}{floor * 1e3:>11.2f}{noise * 1e3:>9.2f}"
                  f"{floor * ITERATIONS:>12.2f}{java / 10:>10.2f}"
                  f"{floor * ITERATIONS / (java / 10):>7.0%}")


if __name__ == "__main__":
    main()
