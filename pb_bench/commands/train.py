"""``pb-bench train``: train one learner on one env with a progress bar and save it.

The learner is ``agents.make(name, config=..., env_id=...)`` (its named configuration
on that env, the constructor's defaults without one; ``--trajectories`` sets m), trained
on the leaderboard's env (:mod:`pb_bench.running.envs`: the env's leaderboard keywords, the
"paper" or "authors" protocol's starts) for ``iterations`` iterations with ``seed``. The
bar shows the iteration, the mean headline metric of the iteration's m sampled
trajectories and the ETA. The learner is saved with ``learner.save(out)``, the file that
``pb-bench evaluate ENV_ID --agent FILE`` and ``agents.load`` read.

``out`` is checked before the training (:func:`pb_core.files.check_output_path`): a path
that cannot be written is refused at once, and an existing file is replaced only with
``overwrite`` (``--overwrite``), the rule of every command that writes a file.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from tqdm import tqdm

import agents
import pb_envs
from agents import configs
from agents.base import IterationRecord
from pb_bench.commands.memory import check_episodes_fit
from pb_bench.results import PROTOCOLS
from pb_bench.running.envs import training_env
from pb_bench.running.experiments import env_kwargs
from pb_core.checks import check_choice, check_positive_int, check_seed
from pb_core.files import check_output_path


def train(
    env_id: str,
    learner: str,
    out: str | os.PathLike,
    config: str | None = None,
    iterations: int = 100,
    seed: int = 0,
    protocol: str = "paper",
    n_trajectories: int | None = None,
    progress: bool = True,
    overwrite: bool = False,
) -> list[IterationRecord]:
    """Train and save the learner (module docstring); its history."""
    check_choice("env id", env_id, pb_envs.ENV_IDS)
    check_choice("protocol", protocol, PROTOCOLS)
    iterations = check_positive_int("iterations", iterations)
    seed = check_seed(seed)
    out = check_output_path(out, overwrite=overwrite)
    params = {} if n_trajectories is None else {
        "n_trajectories": check_positive_int("trajectories", n_trajectories)
    }
    model = agents.make(learner, config=config, env_id=env_id, **params)
    check_episodes_fit("trajectories", model.n_trajectories, env_id, env_kwargs(env_id))
    env = training_env(env_id, env_kwargs(env_id), protocol, model.num_envs)
    try:
        with tqdm(total=iterations, unit="it", desc=f"{learner} on {env_id}",
                  disable=not progress, dynamic_ncols=True, file=sys.stderr) as bar:

            def show(record: IterationRecord, trained: agents.Learner) -> None:
                bar.set_postfix({record.metric: f"{record.mean_metric:.1f}"}, refresh=False)
                bar.update()

            history = model.learn(env, iterations, seed, callback=show)
    finally:
        env.close()
    model.save(out)
    return history


def _config_choices() -> str:
    """Each learner's named configurations, for ``--config``'s help."""
    return "; ".join(
        f"{learner}: {', '.join(configs.available(learner)) or 'none'}"
        for learner in sorted(agents.LEARNERS)
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("env_id", choices=pb_envs.ENV_IDS, metavar="ENV_ID",
                        help=f"one of {', '.join(pb_envs.ENV_IDS)}")
    parser.add_argument("--learner", required=True, choices=sorted(agents.LEARNERS),
                        help="the learner to train (agents.LEARNERS)")
    parser.add_argument("--config", metavar="NAME",
                        help=f"one of the learner's named configurations ({_config_choices()}; "
                        "default: none, the constructor's defaults)")
    parser.add_argument("--iterations", type=int, default=100, metavar="N",
                        help="training iterations (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="the run's seed (default: %(default)s)")
    parser.add_argument("--protocol", choices=PROTOCOLS, default="paper",
                        help="paper: a fresh start every episode; authors: one start drawn per "
                        "run (default: %(default)s)")
    parser.add_argument("--trajectories", type=int, metavar="M",
                        help="trajectories per iteration (default: the learner's)")
    parser.add_argument("--out", required=True, type=Path, metavar="FILE",
                        help="where to save the learner (agents.load reads it)")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing --out")


def run_from_args(args: argparse.Namespace, prog: str = "pb-bench train") -> int:
    try:
        history = train(
            args.env_id, args.learner, args.out, args.config, args.iterations, args.seed,
            args.protocol, args.trajectories, overwrite=args.overwrite,
        )
    except ValueError as error:
        print(f"{prog}: error: {error}", file=sys.stderr)
        return 2
    last = history[-1]
    print(
        f"{args.learner} on {args.env_id}: iteration {last.iteration}, {last.metric} mean "
        f"{last.mean_metric:.2f} over its sampled trajectories, {last.env_steps} env steps; "
        f"saved to {args.out}"
    )
    return 0
