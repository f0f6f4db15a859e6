"""The ``pb-bench`` command line."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import pb_envs
from demos import record as demos_record
from pb_bench import evaluate, leaderboard, train
from pb_bench.controllers import all_controller_names
from pb_bench.experiments import PROFILES
from pb_bench.report_data import DEFAULT_OUT, DEFAULT_RESULTS
from pb_bench.results import profile_dirs
from pb_bench.rollout import rollout


def _env_id(value: str) -> str:
    if value not in pb_envs.ENV_IDS:
        raise argparse.ArgumentTypeError(
            f"unknown env id {value!r}: expected one of {', '.join(pb_envs.ENV_IDS)}"
        )
    return value


def _positive_int(value: str) -> int:
    try:
        number = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid int {value!r}") from None
    if number < 1:
        raise argparse.ArgumentTypeError(f"invalid value {value!r}: expected an int >= 1")
    return number


def _seed(value: str) -> int:
    try:
        number = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid seed {value!r}: expected an int") from None
    if number < 0:
        raise argparse.ArgumentTypeError(f"invalid seed {value!r}: expected an int >= 0")
    return number


def cmd_envs(args: argparse.Namespace) -> int:
    for env_id in pb_envs.ENV_IDS:
        spec = gym.spec(env_id)
        env = gym.make(env_id)
        print(
            f"{env_id:<22} horizon {spec.max_episode_steps:>5}  "
            f"actions {env.action_space}  observations {env.observation_space}"
        )
        env.close()
    return 0


def cmd_rollout(args: argparse.Namespace) -> int:
    try:
        episodes = rollout(args.env_id, args.policy, args.episodes, args.seed, args.num_envs)
    except ValueError as error:
        print(f"pb-bench rollout: error: {error}", file=sys.stderr)
        sys.exit(2)
    lengths = np.array([t.length for t in episodes])
    returns = np.array([t.total_return for t in episodes])
    headlines = np.array([t.headline for t in episodes])
    print(
        f"{args.env_id}  policy {args.policy}  episodes {args.episodes}  seed {args.seed}\n"
        f"{episodes[0].scoring.metric}  mean {headlines.mean():.2f}  std {headlines.std():.2f}\n"
        f"steps  mean {lengths.mean():.2f}  std {lengths.std():.2f}\n"
        f"return mean {returns.mean():.2f}  std {returns.std():.2f}\n"
        f"goal reached {np.mean([t.goal_reached for t in episodes]):.0%}"
    )
    return 0


def cmd_record(args: argparse.Namespace) -> int:
    status = demos_record.run_from_args(args, "pb-bench record")
    if status:
        sys.exit(status)
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from pb_bench.report import write_report  # seaborn and matplotlib load only here

    results_dir, out_dir = profile_dirs(args.profile)
    results_dir = args.results or results_dir
    try:
        readme = Path("README.md") if args.profile == "paper" and args.out is None else None
        written = write_report(
            results_dir, args.out or out_dir, profile=None if args.every_file else args.profile,
            readme=readme if readme is not None and readme.is_file() else None,
        )
    except ValueError as error:
        print(f"pb-bench report: error: {error}", file=sys.stderr)
        sys.exit(2)
    print(f"{written.result_files} result files of the {args.profile} profile from {results_dir}")
    for path in (written.markdown, *written.figures):
        print(f"wrote {path}")
    if written.readme is not None:
        print(f"updated the leaderboard block of {written.readme}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pb-bench", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    envs = commands.add_parser("envs", help="list the registered envs")
    envs.set_defaults(run=cmd_envs)
    rollout_parser = commands.add_parser("rollout", help="run episodes of a policy on a vector env")
    rollout_parser.add_argument("env_id", type=_env_id)
    rollout_parser.add_argument("--policy", default="random", choices=all_controller_names())
    rollout_parser.add_argument("--episodes", type=_positive_int, default=100)
    rollout_parser.add_argument("--seed", type=_seed, default=0)
    rollout_parser.add_argument("--num-envs", type=_positive_int, default=50)
    rollout_parser.set_defaults(run=cmd_rollout)
    record_parser = commands.add_parser(
        "record", help="record your own demonstrations in a pygame window (demos.record)",
        description=demos_record.__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    demos_record.add_arguments(record_parser)
    record_parser.set_defaults(run=cmd_record)
    report_parser = commands.add_parser(
        "report", help="the result files into LEADERBOARD.md and figures (pb_bench.report)",
        description="Read the leaderboard's result files and write LEADERBOARD.md (the tables "
        "and the paper's claims' verdicts) and figures/fig1.png ... fig7.png into --out. For "
        "the paper profile into the default --out, a README.md in the current directory with "
        "the leaderboard block (pb_bench.report.README_START) gets Figure 4 and its table.",
    )
    report_parser.add_argument("--profile", default="paper", choices=PROFILES,
                               help="report this profile's current cells (default: paper)")
    report_parser.add_argument("--every-file", action="store_true",
                               help="read every result file in the directory, not only the "
                               "profile's current cells")
    report_parser.add_argument("--results",
                               help="the result files' directory (default: the profile's, "
                               f"{DEFAULT_RESULTS} for paper, leaderboard/<profile>/results)")
    report_parser.add_argument("--out",
                               help="where LEADERBOARD.md and figures/ go (default: "
                               f"{DEFAULT_OUT}/ for paper, leaderboard/<profile>/); in an "
                               "existing directory only those are replaced")
    report_parser.set_defaults(run=cmd_report)
    for name, module, summary in (
        ("leaderboard", leaderboard, "run the figures' cells that have no result yet"),
        ("train", train, "train a learner with a progress bar and save it"),
        ("evaluate", evaluate, "score a saved learner or your own policy on the protocol"),
    ):
        command = commands.add_parser(
            name, help=summary, description=module.__doc__,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        module.add_arguments(command)
        command.set_defaults(run=lambda args, module=module: module.run_from_args(args))
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
