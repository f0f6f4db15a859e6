"""PolicyBoost's ablation study: which choices make it strong, under the paper's protocol.

Every variant is one of PolicyBoost's named configurations
(``agents/configs/policyboost.toml``) with some of its arguments changed (η = 1, depth
100 unless changed; m = 50). Each runs ``--iterations`` iterations on
Corridor World, Mountain Car and Acrobot under the paper's protocol (a fresh start state
every episode), for ``--seeds`` seeds. At iterations 20, 50 and the last it records two
figures, each the median over seeds and printed as a ratio to the computed optimum
of ``pb_envs.reference``:

- ``sampled``: the mean steps of the m trajectories sampled at that iteration (the
  paper's training curve);
- ``greedy``: the greedy policy (``act(deterministic=True)``) run from the optimum's own
  200 start states (``make_vec(id, num_envs=200)`` reset with seed 0, as
  ``benchmarks/optimal_steps.py`` draws them), the protocol's headline evaluation.

The evaluation runs in the training callback; acting never touches a training stream,
so it does not change the runs. Runs go to ``--workers`` processes (LightGBM runs one
thread in each). ``--out FILE`` appends every run's numbers and the learner's
parameters to a JSON-lines file as it ends, and a rerun with the same file skips the
runs it already holds with today's parameters, so a long study can be stopped and
resumed.

    python benchmarks/policyboost_study.py [--seeds 5] [--iterations 100] [--workers 2]
        [--variants default "default pools 10/1" ...] [--envs ...] [--out study.json]
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor, as_completed

import gymnasium as gym
import numpy as np

import agents
import pb_envs
from agents.episodes import run_episodes
from pb_envs.reference import optimal_steps

CENTRALISED_MEAN = {"objective": "centralised", "baseline": "mean"}
VARIANTS: dict[str, tuple[str, dict]] = {  # name: (named configuration, its overrides)
    "default": ("default", {}),
    "authors": ("authors", {}),
    "paper": ("paper", {}),
    "default ε=0.05": ("default", {"epsilon": 0.05}),
    "default ε=0.1": ("default", {"epsilon": 0.1}),
    "default leaf 0.005": ("default", {"min_leaf_fraction": 0.005}),
    "default leaf 0.001": ("default", {"min_leaf_fraction": 0.001}),
    "default running max": ("default", {"label_scaling": "running_max"}),
    "default prune 1/3": ("default", {"prune_fraction": 1 / 3}),
    "default pools 10/10": ("default", {"pool_uniform": 10}),
    "default pools 10/1": ("default", {"pool_uniform": 1}),
    "default pools 10/1 leaf 0.001": ("default", {"pool_uniform": 1, "min_leaf_fraction": 0.001}),
    "authors ε=0.05": ("authors", {"epsilon": 0.05}),
    "gibbs ranking": ("default", {"sampling": "gibbs"}),
    "gibbs mean": ("default", {**CENTRALISED_MEAN, "sampling": "gibbs"}),
    "greedy mean": ("default", CENTRALISED_MEAN),
    "gibbs importance": ("default", {"objective": "centralised", "baseline": "importance",
                                     "sampling": "gibbs"}),
}
POINTS = (20, 50)


def greedy_steps(learner: agents.Learner, env_id: str) -> float:
    """Mean steps of the greedy policy from the optimum's 200 start states."""
    env = gym.make_vec(env_id, num_envs=200)
    episodes = run_episodes(
        env, lambda obs, rows: (learner.act(obs, deterministic=True), None, None), 200, seed=0
    )
    return float(np.mean([t.headline for t in episodes]))


def make_variant(variant: str) -> agents.Learner:
    config, overrides = VARIANTS[variant]
    return agents.make("policyboost", config=config, **overrides)


def curve_points(iterations: int) -> list[int]:
    return sorted({k for k in POINTS if k < iterations} | {iterations})


def run(variant: str, env_id: str, seed: int, iterations: int) -> dict:
    points = curve_points(iterations)
    greedy: dict[int, float] = {}

    def evaluate(record, learner):
        if record.iteration in points:
            greedy[record.iteration] = greedy_steps(learner, env_id)

    learner = make_variant(variant)
    clock = time.perf_counter()
    history = learner.learn(env_id, iterations, seed, callback=evaluate)
    return {
        "variant": variant, "env": env_id, "seed": seed, "params": learner.get_params(),
        "sampled": {k: history[k - 1].mean_steps for k in points},
        "greedy": {k: greedy[k] for k in points},
        "seconds": time.perf_counter() - clock,
    }


def _read_results(path: str, iterations: int) -> list[dict]:
    """The runs a JSON-lines results file holds for this number of iterations, with the
    parameters their variant has today (a line of a variant since redefined is not one)."""
    try:
        with open(path) as stream:
            lines = [json.loads(line) for line in stream if line.strip()]
    except FileNotFoundError:
        return []
    results = []
    params = {variant: make_variant(variant).get_params() for variant in VARIANTS}
    for line in lines:
        if (max(map(int, line["sampled"])) == iterations
                and line.get("params") == params.get(line["variant"])):
            results.append({
                **line,
                "sampled": {int(k): v for k, v in line["sampled"].items()},
                "greedy": {int(k): v for k, v in line["greedy"].items()},
            })
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--envs", nargs="+", default=list(pb_envs.CLASSIC_ENV_IDS))
    parser.add_argument("--out")
    args = parser.parse_args()

    jobs = [(v, e, s) for v in args.variants for e in args.envs for s in range(args.seeds)]
    done = _read_results(args.out, args.iterations) if args.out else []
    held = {(r["variant"], r["env"], r["seed"]) for r in done}
    clock = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        futures = [pool.submit(run, *job, args.iterations) for job in jobs if job not in held]
        for future in as_completed(futures):
            result = future.result()
            done.append(result)
            if args.out:
                with open(args.out, "a") as stream:
                    stream.write(json.dumps(result) + "\n")
    wall = time.perf_counter() - clock
    results = [r for r in done if (r["variant"], r["env"], r["seed"]) in set(jobs)]

    points = curve_points(args.iterations)
    print(f"PolicyBoost ablation, paper protocol, m = 50, median over {args.seeds} seeds; "
          "each cell sampled / greedy as a ratio to the optimum")
    header = "".join(f"{f'it {k}':>14}" for k in points)
    for env_id in args.envs:
        optimum = optimal_steps(env_id)["mean"]
        print(f"\n{env_id} (optimum {optimum:.1f} steps)")
        print(f"{'variant':<32}{header}{'s/run':>8}")
        for variant in args.variants:
            runs = [r for r in results if r["variant"] == variant and r["env"] == env_id]
            cells = ""
            for k in points:
                sampled = np.median([r["sampled"][k] for r in runs]) / optimum
                greedy = np.median([r["greedy"][k] for r in runs]) / optimum
                cells += f"{sampled:>7.2f}/{greedy:<6.2f}"
            seconds = np.median([r["seconds"] for r in runs])
            print(f"{variant:<32}{cells}{seconds:>8.1f}", flush=True)
    print(f"\nwall time {wall / 60:.1f} min on {args.workers} workers")


if __name__ == "__main__":
    main()
