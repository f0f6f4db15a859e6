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
fit, and the ratio to the authors' Java + WEKA run; the per-iteration fixed cost is the
time of an iteration minus its sampling, split into labels and fit. Without ``--java`` the
Java times are those quoted in the project's issue (61.3 s, 24.5 s and 1.2 s, measured
back to back on a machine like this one on another day; this machine's speed varies by
2x and more from day to day, so a quoted ratio can be off by as much). With ``--java
CMD`` the authors' own code runs first, in the same invocation, and the ratio is to its
wall time in this run (trial 0, the fastest of ``--repeats``).

``--java CMD``: a command that runs the authors' Java for one experiment, called as
``CMD DOMAIN TRIAL ITERATIONS`` (DOMAIN: ``mc``, ``acrobot`` or ``cw``), printing
``it K mean_steps X`` for each iteration K and ``wall_seconds S``, the seconds of its
learning run. Their code is theirs, not part of this project: it is built from their
published source (``snowfeet/policyboosting``: ``RankBoostPoolPolicy`` of commit 5f67f34,
WEKA 3.6.14), with the trajectory reward divided by the horizon (``classic-domains.md``),
a state-action row being the state's features then the action, every random draw seeded
from the trial, and one fixed start per run, as in ``agents/configs/policyboost.toml``.
Part 2 then also prints their median curve over the same number of trials (0, 1, ...).

Part 2, the training curves: the mean steps of the sampled trajectories at iterations 5,
10, 12, 15, 20, 50 and 100, the median over the seeds, next to the authors' anchors
(their code, unseeded, one run each: Mountain Car 164 by iteration 13, and 270 at 13 /
202 at 100 in another run; Acrobot 102 by 19 and 96 by 13; Corridor World about 22-24 by
9-13). The goals: the ``authors`` configuration at or under 200 steps by iteration 15
(Mountain Car), 150 by 20 (Acrobot) and 26 by 10 (Corridor World). Single runs of theirs
are no median: rebuilt on this machine and run seeded, their code misses the Acrobot and
Corridor World goals in the median, and Mountain Car's in one of two rebuilds
(``agents/configs/policyboost.toml`` gives the figures).

Part 3, policy evaluation cost: Ψ for 50 states × all actions against the number of
trees of the final potential.

Part 4, LightGBM's floor: one fit as the learner makes it
(:func:`agents.trees.potential.fit_one_tree` with the default configuration's tree
settings, no pruning) on random rows of each env's width, the median of 20, and 100 such
fits against the 10x goal's whole budget (the Java run's seconds / 10, Part 1's): the
part of the goal that no sampler can buy back.

    python benchmarks/policyboost_speed.py [--seeds 5] [--repeats 3]
        [--configs paper authors default] [--java CMD]
"""

from __future__ import annotations

import argparse
import shlex
import subprocess
import time

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode

import agents
import pb_envs  # noqa: F401  (registers the env ids)
from agents.configs import available
from agents.trees.potential import TreePotential, fit_one_tree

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
JAVA_DOMAINS = {"MountainCar-PB-v0": "mc", "Acrobot-PB-v0": "acrobot", "CorridorWorld-PB-v0": "cw"}
"""The authors' name of each experiment's domain, as ``--java CMD`` takes it."""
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


def java_run(command: str, env_id: str, trial: int) -> tuple[float, list[float]]:
    """One run of the authors' Java (``--java``): its wall seconds and its mean steps at
    every iteration; a one-line error if the command fails or prints something else."""
    argv = [*shlex.split(command), JAVA_DOMAINS[env_id], str(trial), str(ITERATIONS)]
    try:
        done = subprocess.run(argv, capture_output=True, text=True)
    except OSError as error:
        raise SystemExit(f"invalid --java {command!r}: {error}") from None
    lines = [line.split() for line in done.stdout.split("\n")]
    try:
        steps = [float(words[3]) for words in lines if words[:1] == ["it"]]
        walls = [float(words[1]) for words in lines if words[:1] == ["wall_seconds"]]
    except (IndexError, ValueError):
        steps, walls = [], []
    if done.returncode or len(steps) != ITERATIONS or len(walls) != 1:
        raise SystemExit(
            f"invalid --java run {' '.join(argv)!r}: exit code {done.returncode}, "
            f"{len(steps)} 'it K mean_steps X' lines and {len(walls)} 'wall_seconds S' lines, "
            f"expected 0, {ITERATIONS} and 1"
        )
    return walls[0], steps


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
    parser.add_argument("--java", metavar="CMD",
                        help="run the authors' Java for each experiment in this run")
    args = parser.parse_args()

    java_seconds = {env_id: java for env_id, (_, java) in EXPERIMENTS.items()}
    curves: dict[tuple[str, str], list[list[float]]] = {}
    if args.java:
        for env_id in EXPERIMENTS:
            runs = [java_run(args.java, env_id, trial) for trial in range(args.seeds)]
            runs += [java_run(args.java, env_id, 0) for _ in range(args.repeats - 1)]
            java_seconds[env_id] = min(wall for wall, _ in runs[:1] + runs[args.seeds:])
            curves[("their Java", env_id)] = [
                [steps[k - 1] for k in CURVE] for _, steps in runs[: args.seeds]
            ]

    print(f"Part 1: the authors' experiments, seed 0, fixed start, 100 iterations, the "
          f"fastest of {args.repeats} runs; their Java "
          + ("run here, trial 0" if args.java else "as quoted in the issue"))
    print(
        f"{'config':<9}{'env':<22}{'m':>4}{'wall s':>9}{'env steps':>12}{'sample s':>10}"
        f"{'labels s':>10}{'fit s':>8}{'ms/it fixed':>12}{'Java s':>8}{'speed-up':>10}"
    )
    final_learners = {}
    for config in args.configs:
        for env_id, (m, _) in EXPERIMENTS.items():
            java = java_seconds[env_id]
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
    print(f"{'config':<11}{'env':<22}" + "".join(f"{f'it {k}':>9}" for k in CURVE)
          + f"{'goal':>14}{'met':>6}")
    for (config, env_id), runs in sorted(curves.items(), key=lambda item: item[0][1]):
        median = np.median(np.array(runs), axis=0)
        by, bound = GOALS[env_id]
        reached = median[CURVE.index(by)]
        print(f"{config:<11}{env_id:<22}" + "".join(f"{v:>9.1f}" for v in median)
              + f"{f'<= {bound} by {by}':>14}{'yes' if reached <= bound else 'no':>6}")

    print("\nPart 3: Ψ for 50 states × all actions (distinct states), µs per call")
    tree_counts = (1, 10, 25, 50, 100)
    print(f"{'config':<9}{'env':<22}" + "".join(f"{f'{k} trees':>12}" for k in tree_counts))
    for (config, env_id), learner in final_learners.items():
        costs = evaluation_cost(learner, env_id, tree_counts)
        cells = "".join(f"{costs[k]:>12.1f}" if k in costs else f"{'-':>12}" for k in tree_counts)
        print(f"{config:<9}{env_id:<22}{cells}")
    print_fit_floor(java_seconds)


def fit_floor(width: int, rows: int, noise: bool, repeats: int = 20) -> float:
    """Seconds of one learner fit on ``rows`` random rows of ``width`` state features
    and 3 actions, the median of ``repeats`` (module docstring, Part 4): labels that one
    split fits (the fixed cost of a fit), or noise (a tree of the most leaves)."""
    rng = np.random.default_rng(0)
    settings = {**agents.make("policyboost")._tree_settings("gibbs"), "prune_fraction": 0.0}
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


def print_fit_floor(java_seconds: dict[str, float]) -> None:
    print("\nPart 4: LightGBM's floor, ms per fit (median of 20) on labels one split fits "
          "and on noise, and 100 one-split fits against the 10x goal's budget (Java s / 10)")
    print(f"{'env':<22}{'rows':>8}{'one split':>11}{'noise':>9}{'100 fits s':>12}"
          f"{'budget s':>10}{'share':>8}")
    for env_id, java in java_seconds.items():
        width = gym.make(env_id).observation_space.shape[0]
        for rows in (1_000, 10_000):
            floor = fit_floor(width, rows, noise=False)
            noise = fit_floor(width, rows, noise=True)
            print(f"{env_id:<22}{rows:>8,}{floor * 1e3:>11.2f}{noise * 1e3:>9.2f}"
                  f"{floor * ITERATIONS:>12.2f}{java / 10:>10.2f}"
                  f"{floor * ITERATIONS / (java / 10):>7.0%}")


if __name__ == "__main__":
    main()
