"""The greedy evaluation's tie rule (``protocol.md``), old against new, on the committed
leaderboard's kept policies.

Every learner cell whose final policy the paper profile kept (``policy_file``: Figure
4's seed 0 on Corridor World and Mountain Car, Figure 7's five seeds on Ms. Pac-Man) is
evaluated greedily twice on its own held-out evaluation (its episodes and reset seed),
in the same run:

- **first maximiser**, the rule the committed results were computed under: where
  several actions share the maximal preference, the first one listed (every tie
  uniform 0);
- **fair ties**, the protocol's rule: one of them uniformly at random, from each
  episode's own tie generator (:class:`pb_bench.running.evaluation.EpisodeTies`).

The table gives both scores, their difference, the share of the greedy decisions that
were ties, and the stochastic score the result file recorded (the policy as sampled).
A row whose policy has no ties scores the same under both rules; its difference is 0 by
construction, so the table is also a check of the harness.

``--retrain ROW`` (Part 2) also retrains the Figure 4 cells of the row labelled ROW on
Corridor World, every seed of the committed results (whose policies were not kept but
seed 0's), with the cell's own config, and evaluates the final policy under both rules;
the first-maximiser score must equal the committed result's (the same seed gives the
same numbers), which the table checks.

    python benchmarks/greedy_ties.py [--results leaderboard/results] [--figures fig4 fig7]
        [--retrain "PolicyBoost (default)"]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import agents
import pb_envs  # noqa: F401  (registers the env ids)
from pb_bench.reporting.tables import load_results
from pb_bench.results import read_result
from pb_bench.running.envs import training_env
from pb_bench.running.evaluation import EpisodeTies, evaluate, learner_policy


def first_maximiser(learner: agents.Learner):
    """The old rule as a ``make_decide``: every tie takes the first maximiser."""

    def make_decide(env, mode, seed, ties: EpisodeTies):
        def decide(states, rows):
            actions, tied = learner.greedy(states, np.zeros(len(states)))
            ties.record(tied)
            return actions, None, None

        return decide

    return make_decide


def both_rules(learner: agents.Learner, config: dict) -> dict[str, dict]:
    """The greedy evaluation of ``learner`` on ``config``'s evaluation under each rule."""
    evaluation = config["evaluation"]
    return {
        rule: evaluate(config["env_id"], config["env_kwargs"], evaluation["episodes"],
                       evaluation["seed"], policy, modes=("greedy",))["greedy"]
        for rule, policy in (("old", first_maximiser(learner)), ("new", learner_policy(learner)))
    }


def retrain(results, label: str, env_id: str = "CorridorWorld-PB-v0") -> None:
    """Part 2 (module docstring)."""
    cells = results.cells
    chosen = cells[(cells["figure"] == "fig4") & (cells["env_id"] == env_id)
                   & (cells["label"] == label) & (cells["kind"] == "learner")]
    print(f"\nPart 2: {label} on {env_id}, retrained from each committed cell's config")
    print(f"{'protocol':<9}{'seed':>4}{'committed':>11}{'first max':>11}{'fair ties':>11}"
          f"{'change':>9}{'ties':>8}{'same':>6}{'s':>6}")
    changes = {}
    for _, cell in chosen.sort_values(["protocol", "seed"]).iterrows():
        config = read_result(results.root / cell["path"])["config"]
        clock = time.perf_counter()
        learner = agents.LEARNERS[config["learner"]](**config["params"])
        env = training_env(env_id, config["env_kwargs"], config["protocol"], learner.num_envs)
        learner.learn(env, config["iterations"], config["seed"])
        env.close()
        scores = both_rules(learner, config)
        old, new = scores["old"]["mean"], scores["new"]["mean"]
        changes.setdefault(config["protocol"], []).append((old, new))
        print(f"{config['protocol']:<9}{config['seed']:>4}{cell['final']:>11,.1f}{old:>11,.1f}"
              f"{new:>11,.1f}{new - old:>+9,.1f}{100 * scores['new']['tie_fraction']:>7.1f}%"
              f"{'yes' if old == cell['final'] else 'NO':>6}{time.perf_counter() - clock:>6.0f}",
              flush=True)
    for protocol, pairs in changes.items():
        old, new = np.mean(pairs, axis=0)
        print(f"{protocol}: mean over {len(pairs)} seeds, first maximiser {old:.2f}, "
              f"fair ties {new:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--results", default="leaderboard/results")
    parser.add_argument("--figures", nargs="+", default=["fig4", "fig7"])
    parser.add_argument("--retrain", metavar="ROW", help="Part 2's row label (docstring)")
    args = parser.parse_args()
    results = load_results(args.results)
    cells = results.cells
    kept = cells[cells["figure"].isin(args.figures)
                 & cells["policy_file"].map(lambda f: isinstance(f, str))]
    kept = kept.sort_values(["figure", "env_id", "label", "protocol", "seed"])
    print(f"{'figure':<7}{'env':<21}{'row':<46}{'seed':>4}{'episodes':>9}"
          f"{'first max':>11}{'fair ties':>11}{'change':>9}{'ties':>8}{'stoch.':>9}{'s':>6}")
    for _, cell in kept.iterrows():
        document = read_result(Path(args.results) / cell["path"])
        config = document["config"]
        evaluation = config["evaluation"]
        policy = agents.load_policy(Path(args.results) / cell["policy_file"])
        clock = time.perf_counter()
        scores = both_rules(policy, config)
        seconds = time.perf_counter() - clock
        old, new = scores["old"]["mean"], scores["new"]["mean"]
        row = f"{config['label']} ({config['protocol']})"
        print(f"{config['figure']:<7}{config['env_id']:<21}{row:<46}{config['seed']:>4}"
              f"{evaluation['episodes']:>9}{old:>11,.1f}{new:>11,.1f}{new - old:>+9,.1f}"
              f"{100 * scores['new']['tie_fraction']:>7.1f}%{cell['final_stochastic']:>9,.1f}"
              f"{seconds:>6.0f}", flush=True)
        if old != cell["final"]:
            print(f"    note: the result file's greedy score is {cell['final']:,.1f}")
    if args.retrain:
        retrain(results, args.retrain)


if __name__ == "__main__":
    main()
