"""``pb-bench``: the paper's envs, the learners and the leaderboard from the command line.

Each command has its own ``--help``.
"""

from __future__ import annotations

import argparse
import sys
from itertools import groupby
from pathlib import Path

import gymnasium as gym
import numpy as np

import pb_envs
from demos import record as demos_record
from pb_bench.commands import evaluate, train
from pb_bench.commands.help_text import plain_text
from pb_bench.commands.rollout import rollout
from pb_bench.results import DEFAULT_OUT, DEFAULT_RESULTS_DIR, PROFILES, profile_dirs
from pb_bench.running import leaderboard
from pb_bench.running.controllers import all_controller_names, controllers_for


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


ENVS_DESCRIPTION = """\
List the registered envs, one a line: the id, the horizon (max_episode_steps), the action
space and the observation space. A Box is shown as its shape, its dtype and its bounds,
where ``n x [low, high]`` is a run of n dimensions with the same bounds."""


def describe_space(space: gym.Space) -> str:
    """``space`` on one line: a Box as shape, dtype and its bounds' runs (ENVS_DESCRIPTION)."""
    if not isinstance(space, gym.spaces.Box):
        return " ".join(str(space).split())
    runs = groupby(zip(space.low.ravel().tolist(), space.high.ravel().tolist(), strict=True))
    bounds = []
    for (low, high), run in runs:
        count = len(list(run))
        bounds.append(("" if count == 1 else f"{count} x ") + f"[{low:g}, {high:g}]")
    return f"Box{space.shape} {space.dtype} in {', '.join(bounds)}"


def cmd_envs(args: argparse.Namespace) -> int:
    rows = []
    for env_id in pb_envs.ENV_IDS:
        env = gym.make(env_id)
        rows.append((
            env_id, gym.spec(env_id).max_episode_steps, describe_space(env.action_space),
            describe_space(env.observation_space),
        ))
        env.close()
    id_width = max(len(row[0]) for row in rows)
    horizon_width = max(len(str(row[1])) for row in rows)
    actions_width = max(len(row[2]) for row in rows)
    for env_id, horizon, actions, observations in rows:
        print(
            f"{env_id:<{id_width}}  horizon {horizon:>{horizon_width}}  "
            f"actions {actions:<{actions_width}}  observations {observations}"
        )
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
    scoring = episodes[0].scoring
    print(
        f"{args.env_id}  policy {args.policy}  episodes {args.episodes}  seed {args.seed}\n"
        f"{scoring.metric}  mean {headlines.mean():.2f}  std {headlines.std():.2f}\n"
        f"steps  mean {lengths.mean():.2f}  std {lengths.std():.2f}\n"
        f"return mean {returns.mean():.2f}  std {returns.std():.2f}"
    )
    if scoring.goal != "none":  # an env without a goal (the helicopter) has its headline only
        print(f"goal reached {np.mean([t.goal_reached for t in episodes]):.0%}")
    return 0


def cmd_record(args: argparse.Namespace) -> int:
    status = demos_record.run_from_args(args, "pb-bench record")
    if status:
        sys.exit(status)
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from pb_bench.reporting.report import write_report  # seaborn and matplotlib load only here

    results_dir, out_dir = profile_dirs(args.profile)
    results_dir = args.results or results_dir
    try:
        readme = Path("README.md") if args.profile == "paper" and args.out is None else None
        written = write_report(
            results_dir, args.out or out_dir, profile=None if args.every_file else args.profile,
            experiments_dir=args.experiments,
            readme=readme if readme is not None and readme.is_file() else None,
            progress=lambda line: print(f"pb-bench report: {line}", file=sys.stderr, flush=True),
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


EXAMPLES = """\
examples:
  pb-bench envs
  pb-bench rollout MountainCar-PB-v0 --policy velocity-sign --episodes 20
  pb-bench train MountainCar-PB-v0 --learner policyboost --iterations 20 --out pb.json
  pb-bench evaluate MountainCar-PB-v0 --agent pb.json --episodes 20
  pb-bench evaluate MountainCar-PB-v0 --agent my_module:my_policy
  pb-bench leaderboard --profile smoke && pb-bench report --profile smoke"""

ROLLOUT_DESCRIPTION = """\
Run episodes of a reference controller on the env's native vector env, and print the
mean and standard deviation over the episodes of the env's headline metric, the steps and
the return, and, on an env with a goal, how often the goal was reached. The seed is split
into the env's and the controller's (pb_bench.commands.rollout), so the same seed gives the same
numbers."""


def _rollout_epilog() -> str:
    width = max(map(len, pb_envs.ENV_IDS))
    lines = [f"  {env_id:<{width}}  {', '.join(sorted(controllers_for(env_id)))}"
             for env_id in pb_envs.ENV_IDS]
    return "the controllers that fit each env (--policy):\n" + "\n".join(lines)


def _add_parser(commands: argparse._SubParsersAction, name: str, summary: str,
                description: str, epilog: str | None = None) -> argparse.ArgumentParser:
    """A command whose description (reST, a docstring) is shown as plain text."""
    return commands.add_parser(
        name, help=summary, description=plain_text(description), epilog=epilog,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pb-bench", description=plain_text(__doc__), epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    envs = _add_parser(commands, "envs", "list the registered envs", ENVS_DESCRIPTION)
    envs.set_defaults(run=cmd_envs)
    rollout_parser = _add_parser(
        commands, "rollout", "run episodes of a reference controller on a vector env",
        ROLLOUT_DESCRIPTION, _rollout_epilog(),
    )
    rollout_parser.add_argument("env_id", type=_env_id, metavar="ENV_ID",
                                help=f"one of {', '.join(pb_envs.ENV_IDS)}")
    rollout_parser.add_argument("--policy", default="random", choices=all_controller_names(),
                                metavar="NAME",
                                help="the reference controller; the ones that fit each env are "
                                "listed below (default: %(default)s)")
    rollout_parser.add_argument("--episodes", type=_positive_int, default=100, metavar="N",
                                help="episodes to run (default: %(default)s)")
    rollout_parser.add_argument("--seed", type=_seed, default=0, metavar="S",
                                help="the run's seed, an int >= 0 (default: %(default)s)")
    rollout_parser.add_argument("--num-envs", type=_positive_int, default=50, metavar="N",
                                help="rows of the vector env, at most --episodes are used "
                                "(default: %(default)s)")
    rollout_parser.set_defaults(run=cmd_rollout)
    record_parser = _add_parser(
        commands, "record", "record your own demonstrations in a pygame window (demos.record)",
        demos_record.__doc__,
    )
    demos_record.add_arguments(record_parser)
    record_parser.set_defaults(run=cmd_record)
    report_parser = _add_parser(
        commands, "report",
        "the result files into LEADERBOARD.md and figures (pb_bench.reporting.report)",
        "Read the leaderboard's result files and write LEADERBOARD.md (the tables and the "
        "paper's claims' verdicts) and figures/fig1.png ... fig7.png into --out, printing "
        "each stage as it starts. For the paper profile into the default --out, a README.md "
        "in the current directory with the leaderboard block "
        "(pb_bench.reporting.report.README_START) gets Figure 4 and its table.",
    )
    report_parser.add_argument("--profile", default="paper", choices=PROFILES,
                               help="report this profile's current cells (default: paper)")
    report_parser.add_argument("--every-file", action="store_true",
                               help="read every result file in the directory, not only the "
                               "profile's current cells")
    report_parser.add_argument("--results", metavar="DIR",
                               help="the result files' directory (default: the profile's, "
                               f"{DEFAULT_RESULTS_DIR} for paper, leaderboard/<profile>/results)")
    report_parser.add_argument("--out", metavar="DIR",
                               help="where LEADERBOARD.md and figures/ go (default: "
                               f"{DEFAULT_OUT}/ for paper, leaderboard/<profile>/); in an "
                               "existing directory only those are replaced")
    report_parser.add_argument("--experiments", type=Path, metavar="DIR",
                               help="the directory of your own figures the results were run "
                               "from (pb-bench leaderboard --experiments DIR)")
    report_parser.set_defaults(run=cmd_report)
    for name, module, summary in (
        ("leaderboard", leaderboard, "run the figures' cells that have no result yet"),
        ("train", train, "train a learner with a progress bar and save it"),
        ("evaluate", evaluate, "score a saved learner or your own policy on the protocol"),
    ):
        command = _add_parser(commands, name, summary, module.__doc__)
        module.add_arguments(command)
        command.set_defaults(run=lambda args, module=module: module.run_from_args(args))
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
