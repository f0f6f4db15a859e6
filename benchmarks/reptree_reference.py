"""The ``authors`` configuration with WEKA's own REPTree as its tree learner, next to the
same configuration on LightGBM: is :mod:`agents.trees.potential`'s emulation of the authors'
trees (LightGBM leaves of 0.1% of the examples, reduced-error pruning on a held-out third,
:mod:`agents.trees.pruning`) as good as the trees it emulates?

The authors fitted every h_t with WEKA's ``REPTree`` at its defaults and depth 100 (at
least 2 examples per leaf, no split below 0.001 of the root's variance, three folds: grown
on two, reduced-error pruned on the third, backfitted on all), the action a nominal
attribute. ``benchmarks/java/RepTreeForest.java`` holds such a forest in a Java process;
:class:`WekaPotential` puts it where :class:`agents.trees.potential.TreePotential` would be,
and everything else (sampler, labels, pools, scaling) is the learner's own. REPTree draws
its folds with WEKA's default seed, 1, as the authors' code did; the configuration's
``min_leaf_fraction`` and ``prune_fraction`` do not apply to it.

The experiments are those of ``benchmarks/policyboost_speed.py`` (fixed start, m = 50, 30
on Corridor World), ``--iterations`` each (20 unless told: the reproduction goals are
due by iterations 15, 20 and 10); the table gives the median over ``--seeds`` seeds of the
sampled trajectories' mean steps, each seed's value at the goal's iteration, and the
wall time of all seeds as a ratio to LightGBM's. It needs Java and WEKA 3.6 (Debian's
``weka`` package: ``apt-get install weka``, which puts the jar at the default
``--weka-jar``); the WEKA trees are evaluated through a pipe, so they are slow.

    python benchmarks/reptree_reference.py [--seeds 5] [--iterations 20]
        [--envs CorridorWorld-PB-v0 ...] [--weka-jar /usr/share/java/weka.jar]
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import pb_envs  # noqa: F401  (registers the env ids)
from agents.configs import named_params
from agents.policyboost import PolicyBoost

from policyboost_speed import EXPERIMENTS, GOALS, experiment_env

JAVA_SOURCE = Path(__file__).with_name("java") / "RepTreeForest.java"
CURVE = (5, 10, 15, 20)


class WekaPotential:
    """Ψ(s, a) = Ψ0 + Σ_t h_t(s, a) over WEKA REPTrees held by a ``RepTreeForest`` process
    (module docstring); the calls of :class:`agents.trees.potential.TreePotential` that
    PolicyBoost makes."""

    def __init__(self, n_actions: int, initial_value: float, classpath: str):
        self.n_actions = n_actions
        self.initial_value = initial_value
        self.classpath = classpath
        self.n_trees = 0
        self._process: subprocess.Popen | None = None

    def _forest(self, width: int) -> subprocess.Popen:
        if self._process is None:
            self._process = subprocess.Popen(
                ["java", "-cp", self.classpath, "RepTreeForest", str(width), str(self.n_actions)],
                stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
            )
        return self._process

    def close(self) -> None:
        if self._process is not None:
            self._process.stdin.close()
            self._process.wait()
            self._process = None

    def fit_tree(self, states, actions, labels, step_size: float, seed: int) -> str | None:
        """One REPTree on η·labels (a regression tree's leaves scale with its labels, so
        that is η·h_t); none when every label is 0, as the learner's own potential."""
        labels = np.asarray(labels, dtype=np.float64)
        if not labels.any():
            return None
        states = np.asarray(states, dtype=np.float64).reshape(len(labels), -1)
        forest = self._forest(states.shape[1])
        rows = np.column_stack((states, actions, step_size * labels))
        forest.stdin.write(f"FIT {len(rows)}\n{_lines(rows)}")
        forest.stdin.flush()
        answer = forest.stdout.readline()
        if not answer.startswith("OK"):
            raise RuntimeError(f"RepTreeForest failed to fit a tree: {answer!r}")
        self.n_trees += 1
        return answer.strip()

    def values(self, states: np.ndarray) -> np.ndarray:
        return self.initial_value + self.increment(states, since=0)

    def increment(self, states: np.ndarray, since: int, until: int | None = None) -> np.ndarray:
        states = np.asarray(states, dtype=np.float64).reshape(len(states), -1)
        until = self.n_trees if until is None else min(until, self.n_trees)
        if until <= since:
            return np.zeros((len(states), self.n_actions))
        forest = self._forest(states.shape[1])
        forest.stdin.write(f"PRED {len(states)} {since} {until}\n{_lines(states)}")
        forest.stdin.flush()
        return np.array(
            [forest.stdout.readline().split() for _ in range(len(states))], dtype=np.float64
        )


def _lines(rows: np.ndarray) -> str:
    """Rows as lines of round-tripping decimals (repr), read by Double.parseDouble."""
    return "".join(" ".join(map(repr, row)) + "\n" for row in rows.tolist())


class WekaPolicyBoost(PolicyBoost):
    """PolicyBoost whose discrete potential is a :class:`WekaPotential`."""

    classpath = ""

    def _discrete_policy(self, n_actions: int, action_columns: np.ndarray | None = None) -> None:
        super()._discrete_policy(n_actions, action_columns)
        self.potential = WekaPotential(n_actions, self.initial_potential, self.classpath)


def run(learner_class: type[PolicyBoost], env_id: str, seed: int, iterations: int) -> list[float]:
    learner = learner_class(
        **named_params("policyboost", "authors", env_id), n_trajectories=EXPERIMENTS[env_id][0]
    )
    history = learner.learn(experiment_env(env_id), iterations, seed)
    if isinstance(learner.potential, WekaPotential):
        learner.potential.close()
    return [record.mean_steps for record in history]


def compile_forest(weka_jar: Path, directory: str) -> str:
    """The classpath of RepTreeForest compiled into ``directory`` against ``weka_jar``."""
    if shutil.which("javac") is None or shutil.which("java") is None:
        sys.exit("java and javac not found on PATH: expected a JDK "
                 "(Debian: apt-get install default-jdk)")
    if not weka_jar.is_file():
        sys.exit(f"invalid --weka-jar {str(weka_jar)!r}: no such file; expected WEKA 3.6's jar "
                 "(Debian: apt-get install weka)")
    subprocess.run(
        ["javac", "-nowarn", "-cp", str(weka_jar), "-d", directory, str(JAVA_SOURCE)],
        check=True, capture_output=True,
    )
    return f"{weka_jar}:{directory}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--iterations", type=int, default=20)
    parser.add_argument("--envs", nargs="+", choices=list(EXPERIMENTS), default=list(EXPERIMENTS))
    parser.add_argument("--weka-jar", type=Path, default=Path("/usr/share/java/weka.jar"))
    args = parser.parse_args()
    curve = [k for k in CURVE if k <= args.iterations]

    with tempfile.TemporaryDirectory() as classes:
        WekaPolicyBoost.classpath = compile_forest(args.weka_jar, classes)
        print(f"The authors configuration, fixed start, median of {args.seeds} seeds: mean "
              "steps of the sampled trajectories, and each seed's at the goal's iteration")
        print(f"{'env':<22}{'trees':<10}" + "".join(f"{f'it {k}':>9}" for k in curve)
              + f"{'goal':>14}  {'per seed at the goal':<34}{'wall s':>8}{'ratio':>7}")
        for env_id in args.envs:
            by, bound = GOALS[env_id]
            lightgbm_wall = None
            for trees, learner_class in (("LightGBM", PolicyBoost), ("REPTree", WekaPolicyBoost)):
                clock = time.perf_counter()
                runs = np.array([run(learner_class, env_id, seed, args.iterations)
                                 for seed in range(args.seeds)])
                wall = time.perf_counter() - clock
                lightgbm_wall = lightgbm_wall or wall
                median = np.median(runs, axis=0)
                at_goal = (" ".join(f"{v:.1f}" for v in runs[:, by - 1])
                           if by <= args.iterations else "-")
                print(f"{env_id:<22}{trees:<10}" + "".join(f"{median[k - 1]:>9.1f}" for k in curve)
                      + f"{f'<= {bound} by {by}':>14}  {at_goal:<34}{wall:>8.1f}"
                      f"{wall / lightgbm_wall:>6.1f}x", flush=True)


if __name__ == "__main__":
    main()
