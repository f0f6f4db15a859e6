"""Ms. Pac-Man learning (the paper's Figure 7): PolicyBoost, PolicyBoost_demo and NPPG
against the reference controllers, and what the shipped demonstrations score.

The learners run on ``PacMan-PB-v0`` with the paper's features, ``decision="junction"``
(one decision per junction), m = 50, random ghosts, the paper protocol:

- ``policyboost``: the default configuration;
- ``policyboost_demo``: the same plus the 10 shipped demonstrations
  (``demos.SHIPPED_DEMOS``, replayed into junction steps) in Pool_best (section 3.5);
- ``nppg``: NPPG has no tuned Pac-Man setting (the paper gives none either): its
  constructor defaults (η = 0.1, ε = 0.2, Gibbs draws) with ``stationary_rate`` 1, every
  step an example (a game has no burn-in from a start distribution);
- ``policyboost_af``, ``policyboost_demo_af``: the first two with
  ``action_features="env"``, the trees' rows led by each move's own block of features
  (:mod:`agents.trees.potential`).

Each runs for ``--seeds`` seeds, up to ``--iterations`` iterations or until the run has
used ``--minutes`` of wall time (the issue: "as many iterations as fit in about 20
minutes"). The table gives the mean game score of the sampled games per iteration
(median over seeds), the last iteration's, and the wall time, next to the controllers'
mean over ``--games`` games (random, greedy nearest pill, the starter) and the shipped
demos' own mean score, all measured in the same run. The goal (claim C7):
PolicyBoost_demo above the demos' mean and above PolicyBoost alone at the end, both
above the greedy controller. Finished runs are lines of the JSONL file ``--out``; runs
already there are not run again, so a killed run resumes.

    python benchmarks/pacman_demos.py [--seeds 3] [--minutes 20] [--iterations 1000]
        [--workers 2] [--learners LABEL ...] [--out pacman_demos.jsonl]
"""

from __future__ import annotations

import argparse
import json
import os
from concurrent.futures import ProcessPoolExecutor, as_completed

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode

import agents
import demos
import pb_envs
from agents.episodes import run_episodes
from pb_envs.pacman.controllers import CONTROLLERS

from budget import budgeted_curve

ENV_ID = pb_envs.PACMAN_ID
ENV_KWARGS = {"decision": "junction", "obs_type": "features"}
LEARNERS = {  # label: (learner, parameters, with the shipped demonstrations)
    "policyboost": ("policyboost", {}, False),
    "policyboost_demo": ("policyboost", {}, True),
    "nppg": ("nppg", {"stationary_rate": 1.0}, False),
    "policyboost_af": ("policyboost", {"action_features": "env"}, False),
    "policyboost_demo_af": ("policyboost", {"action_features": "env"}, True),
}
CONTROLLER_NAMES = ("random", "greedy", "starter")
CURVE = (1, 5, 10, 20, 30, 50, 75, 100, 150, 200, 300, 400, 500)
M = 50


def shipped_demonstrations() -> list:
    return demos.load(demos.SHIPPED_DEMOS, decision=ENV_KWARGS["decision"])


def learning_run(label: str, seed: int, iterations: int, minutes: float) -> dict:
    """One learner for one seed: the mean score per iteration and the wall time."""
    name, params, with_demos = LEARNERS[label]
    if with_demos:
        params = {**params, "demonstrations": shipped_demonstrations()}
    learner = agents.make(name, **params)
    env = gym.make_vec(
        ENV_ID, num_envs=M, autoreset_mode=AutoresetMode.DISABLED, **ENV_KWARGS
    )
    curve, seconds = budgeted_curve(learner, env, iterations, seed, minutes)
    return {"label": label, "seed": seed, "seconds": seconds, "curve": curve}


def controller_score(name: str, games: int, seed: int) -> float:
    """A controller's mean score over ``games`` games (tick decisions, its own setting)."""
    env = gym.make_vec(ENV_ID, num_envs=min(games, 100), autoreset_mode=AutoresetMode.DISABLED)
    controller = CONTROLLERS[name](env, seed=seed)

    def decide(states, rows):
        return controller.act(states, rows=rows), None, None

    return float(np.mean([t.headline for t in run_episodes(env, decide, games, seed=seed)]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--iterations", type=int, default=1000)
    parser.add_argument("--minutes", type=float, default=20.0, help="wall-time budget per run")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--games", type=int, default=200, help="games per controller")
    parser.add_argument("--learners", nargs="+", choices=list(LEARNERS), default=list(LEARNERS))
    parser.add_argument("--out", default="pacman_demos.jsonl")
    args = parser.parse_args()
    os.environ.setdefault("OMP_NUM_THREADS", "1")

    done = []
    if os.path.exists(args.out):
        with open(args.out) as lines:
            done = [json.loads(line) for line in lines if line.strip()]
    have = {(r["label"], r["seed"]) for r in done}
    todo = [(lb, s) for lb in args.learners for s in range(args.seeds) if (lb, s) not in have]
    with ProcessPoolExecutor(args.workers) as pool:
        futures = [
            pool.submit(learning_run, label, seed, args.iterations, args.minutes)
            for label, seed in todo
        ]
        for future in as_completed(futures):
            result = future.result()
            done.append(result)
            with open(args.out, "a") as lines:
                lines.write(json.dumps(result) + "\n")
            print(f"done: {result['label']} seed {result['seed']} "
                  f"({len(result['curve'])} iterations, {result['seconds']:.0f} s)", flush=True)

    demo_scores = [t.headline for t in shipped_demonstrations()]
    references = {name: controller_score(name, args.games, seed=0) for name in CONTROLLER_NAMES}
    print(f"\nshipped demos: mean score {np.mean(demo_scores):.0f} "
          f"({', '.join(f'{s:.0f}' for s in demo_scores)})")
    print("controllers (tick decisions, " + f"{args.games} games): " + ", ".join(
        f"{name} {score:.0f}" for name, score in references.items()))
    runs = {label: [r for r in done if r["label"] == label and r["seed"] < args.seeds]
            for label in LEARNERS}
    longest = max((len(r["curve"]) for rs in runs.values() for r in rs), default=0)
    points = [i for i in CURVE if i <= longest]
    print("\nmean score of the sampled games, median over seeds (m = 50, junction decisions)")
    print(f"{'learner':<21}" + "".join(f"{'it ' + str(i):>9}" for i in points)
          + f"{'last':>9}{'its':>6}{'s/run':>8}{'seeds':>7}")
    finals = {}
    for label, rs in runs.items():
        if not rs:
            continue
        cells = []
        for i in points:
            values = [r["curve"][i - 1] for r in rs if len(r["curve"]) >= i]
            cells.append(f"{np.median(values):9.0f}" if len(values) == len(rs) else f"{'-':>9}")
        finals[label] = float(np.median([np.mean(r["curve"][-5:]) for r in rs]))
        print(f"{label:<21}" + "".join(cells) + f"{finals[label]:9.0f}"
              f"{np.median([len(r['curve']) for r in rs]):6.0f}"
              f"{np.median([r['seconds'] for r in rs]):8.0f}{len(rs):7d}")
    print("\n'last' is the mean of each run's last 5 iterations, median over seeds.")
    demo_mean, greedy = float(np.mean(demo_scores)), references["greedy"]
    for rows, plain, demo in (("", "policyboost", "policyboost_demo"),
                              ("with action features, ", "policyboost_af", "policyboost_demo_af")):
        if not {plain, demo} <= set(finals):
            continue
        checks = [
            ("PolicyBoost_demo above the demos' mean", finals[demo] > demo_mean),
            ("PolicyBoost_demo above PolicyBoost", finals[demo] > finals[plain]),
            ("both above the greedy controller", min(finals[plain], finals[demo]) > greedy),
        ]
        for claim, holds in checks:
            print(f"  {rows}{claim}: {'yes' if holds else 'no'}")


if __name__ == "__main__":
    main()
