"""Why PolicyBoost's Acrobot curve rises again late in a run: the evidence, per iteration.

A run records, at every iteration, the mean steps of its sampled trajectories, the spread
(standard deviation) of R(τ) over the training set S_t ∪ Pool_best ∪ Pool_uniform, and
the largest |label| before any rescaling. Under ``label_scaling="max_abs"`` every tree
is fitted to labels rescaled to a largest magnitude of 1, whatever that largest label
was: when the trajectories come to agree, the spread of R(τ) and the raw labels shrink
by orders of magnitude while the rescaled labels keep full size, so each new tree moves
Ψ as far as the first trees did, on differences that are mostly noise. The script prints
those columns next to each other for both scalings (``max_abs`` and ``running_max``,
which divides by the run's largest label so far), so the two can be compared row by row.

    python benchmarks/policyboost_drift.py [--env Acrobot-PB-v0] [--seeds 0 1 2]
        [--iterations 100] [--every 10] [key=value ...]   (PolicyBoost arguments)
"""

from __future__ import annotations

import argparse
import ast

import numpy as np

import pb_envs  # noqa: F401  (registers the env ids)
from agents.policyboost import PolicyBoost


class RecordingPolicyBoost(PolicyBoost):
    """PolicyBoost that keeps, per iteration, the spread of R(τ) and the raw label size."""

    def _labels(self, training, n_actions):
        rewards = np.array([s.trajectory.trajectory_reward for s in training])
        scaling, self.label_scaling = self.label_scaling, "none"
        raw = super()._labels(training, n_actions)
        self.label_scaling = scaling
        self.records.append((float(rewards.std()), float(np.abs(raw).max())))
        return super()._labels(training, n_actions)


def run(env_id: str, seed: int, iterations: int, params: dict) -> list[tuple]:
    learner = RecordingPolicyBoost(**params)
    learner.records = []
    history = learner.learn(env_id, iterations, seed)
    return [(r.mean_steps, *rec) for r, rec in zip(history, learner.records, strict=True)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="Acrobot-PB-v0")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--every", type=int, default=10)
    parser.add_argument("params", nargs="*", help="PolicyBoost arguments, key=value")
    args = parser.parse_args()
    params = {k: ast.literal_eval(v) for k, v in (p.split("=", 1) for p in args.params)}
    print(f"{args.env}, paper protocol, PolicyBoost({params}); per iteration: mean steps, "
          "sd of R(τ) over the training set, largest raw |label|; median over seeds "
          f"{args.seeds}")
    results = {
        scaling: np.array([
            run(args.env, seed, args.iterations, {**params, "label_scaling": scaling})
            for seed in args.seeds
        ])
        for scaling in ("max_abs", "running_max")
    }
    header = "".join(f"{f'{s} steps':>20}{'sd R':>9}{'raw max':>10}" for s in results)
    print(f"{'it':>4}{header}")
    for k in range(args.every - 1, args.iterations, args.every):
        cells = ""
        for values in results.values():
            steps, spread, largest = np.median(values[:, k, :], axis=0)
            cells += f"{steps:>20.1f}{spread:>9.4f}{largest:>10.2e}"
        print(f"{k + 1:>4}{cells}", flush=True)


if __name__ == "__main__":
    main()
