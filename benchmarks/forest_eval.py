"""Ψ's evaluation and growth: the compiled forest against LightGBM, in the same run.

The trees are fitted as ``agents.trees.potential.TreePotential`` fits them (its
``tree_params``: one round, depth 100, smallest leaf 0.5 % of the examples, so at most
200 leaves), one ``lgb.train`` per tree on 20,000 examples of 4 state features and 3
actions, with labels that depend on the state and the action plus noise.

Part 1, evaluation: µs per call of Ψ over the first k trees for 50 fresh states × 3
actions, ``Forest.predict_actions`` against LightGBM's ``predict`` (``raw_score``,
``num_threads=1``) of the merged model over the 150 repeated rows, built in each call
as ``TreePotential.increment`` builds them. Both give the same numbers bit for bit
(checked here too). Each figure is the median of ``--repeats`` timings of a loop of
calls lasting about ``--seconds``.

Part 2, growth: the time to add the t-th tree, ``Forest.append`` of its one-tree model
text (median of 20 appends, each to a fresh forest of t - 1 trees) against parsing the
merged model of t trees with ``lgb.Booster(model_str=...)``, which the potential does
after every fit today (median of 5; the string join is not counted).

    python benchmarks/forest_eval.py [--seconds 0.2] [--repeats 5] [--seed 0]
"""

from __future__ import annotations

import argparse
import time

import lightgbm as lgb
import numpy as np

from agents.trees.forest import Forest
from agents.trees.potential import TreePotential

N_EXAMPLES = 20_000
N_STATE_FEATURES = 4
N_ACTIONS = 3
N_STATES = 50
TREE_COUNTS = (1, 10, 50, 100, 200)
APPEND_AT = (10, 100, 200)


def fit_tree_texts(n_trees: int, seed: int) -> list[str]:
    """The one-tree model texts of ``n_trees`` successive fits, as the potential makes them."""
    rng = np.random.default_rng(seed)
    potential = TreePotential(N_ACTIONS, num_threads=1)
    states = rng.uniform(-1.0, 1.0, size=(N_EXAMPLES, N_STATE_FEATURES))
    actions = rng.integers(0, N_ACTIONS, N_EXAMPLES)
    inputs = potential.features(states, actions)
    texts = []
    for t in range(n_trees):
        weights = rng.normal(size=N_STATE_FEATURES)
        labels = np.sin(states @ weights + actions) + 0.5 * rng.normal(size=N_EXAMPLES)
        dataset = lgb.Dataset(
            inputs, labels, categorical_feature=[N_STATE_FEATURES], params={"verbosity": -1}
        )
        params = potential.tree_params(labels, step_size=0.1, seed=seed * 1000 + t)
        texts.append(lgb.train(params, dataset, num_boost_round=1).model_to_string())
    return texts


def median_seconds(call, seconds: float, repeats: int) -> float:
    """The median over ``repeats`` of the mean time of a call, in loops of about ``seconds``."""
    began, warm_up = time.perf_counter(), 0
    while time.perf_counter() - began < seconds / 4:
        call()
        warm_up += 1
    loops = max(1, int(seconds * warm_up / (time.perf_counter() - began)))
    timings = []
    for _ in range(repeats):
        began = time.perf_counter()
        for _ in range(loops):
            call()
        timings.append((time.perf_counter() - began) / loops)
    return float(np.median(timings))


def lightgbm_values(booster: lgb.Booster, states: np.ndarray, n_trees: int) -> np.ndarray:
    """Ψ's increment the way TreePotential.increment computes it: one predict, repeated rows."""
    n = len(states)
    rows = np.column_stack(
        (np.repeat(states, N_ACTIONS, axis=0), np.tile(np.arange(N_ACTIONS), n).astype(float))
    )
    raw = booster.predict(
        rows, raw_score=True, start_iteration=0, num_iteration=n_trees, num_threads=1
    )
    return raw.reshape(n, N_ACTIONS)


def forest_of(texts: list[str]) -> Forest:
    forest = Forest()
    for text in texts:
        forest.append(text)
    return forest


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=0.2)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    clock = time.perf_counter()
    texts = fit_tree_texts(max(TREE_COUNTS), args.seed)
    forest = forest_of(texts)
    booster = lgb.Booster(model_str=forest.model_string())
    leaves = [tree["num_leaves"] for tree in booster.dump_model()["tree_info"]]
    print(
        f"{len(texts)} trees fitted in {time.perf_counter() - clock:.1f} s on {N_EXAMPLES:,} "
        f"examples; leaves per tree: mean {np.mean(leaves):.0f}, max {max(leaves)}"
    )
    states = np.random.default_rng(args.seed + 1).uniform(-1.2, 1.2, (N_STATES, N_STATE_FEATURES))
    clock = time.perf_counter()
    forest.predict_actions(states, N_ACTIONS, 0, 1)
    print(f"first call (numba compile or cache load): {time.perf_counter() - clock:.2f} s")

    print(f"\nΨ for {N_STATES} states × {N_ACTIONS} actions, µs per call")
    print(f"{'trees':>6}{'Forest':>10}{'LightGBM':>11}{'ratio':>9}{'identical':>11}")
    for k in TREE_COUNTS:
        ours = forest.predict_actions(states, N_ACTIONS, 0, k)
        identical = np.array_equal(ours, lightgbm_values(booster, states, k))
        forest_us = 1e6 * median_seconds(
            lambda k=k: forest.predict_actions(states, N_ACTIONS, 0, k), args.seconds, args.repeats
        )
        lightgbm_us = 1e6 * median_seconds(
            lambda k=k: lightgbm_values(booster, states, k), args.seconds, args.repeats
        )
        print(
            f"{k:>6}{forest_us:>10.1f}{lightgbm_us:>11.1f}{lightgbm_us / forest_us:>8.1f}x"
            f"{'yes' if identical else 'NO':>11}"
        )

    print("\nAdding the t-th tree, µs")
    print(f"{'t':>6}{'append':>10}{'re-parse':>11}{'ratio':>9}")
    for t in APPEND_AT:
        appends = []
        for _ in range(20):
            grown = forest_of(texts[: t - 1])
            began = time.perf_counter()
            grown.append(texts[t - 1])
            appends.append(time.perf_counter() - began)
        merged = forest_of(texts[:t]).model_string()
        parses = []
        for _ in range(5):
            began = time.perf_counter()
            lgb.Booster(model_str=merged)
            parses.append(time.perf_counter() - began)
        append_us, parse_us = 1e6 * np.median(appends), 1e6 * np.median(parses)
        print(f"{t:>6}{append_us:>10.1f}{parse_us:>11.1f}{parse_us / append_us:>8.1f}x")


if __name__ == "__main__":
    main()
