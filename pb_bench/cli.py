"""The ``pb-bench`` command line."""

from __future__ import annotations

import argparse
import sys

import gymnasium as gym
import numpy as np

import pb_envs
from demos import record as demos_record
from pb_bench.controllers import all_controller_names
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
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
