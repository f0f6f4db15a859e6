"""The ``pb-bench`` command line."""

from __future__ import annotations

import argparse
import sys

import gymnasium as gym
from tqdm import tqdm

import pb_envs
from agents.reference import REFERENCE_POLICIES, check_policy_fits
from pb_bench.rollout import run_episodes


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
        return int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid seed {value!r}: expected an int") from None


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
        check_policy_fits(args.policy, args.env_id)
    except ValueError as error:
        print(f"pb-bench rollout: error: {error}", file=sys.stderr)
        sys.exit(2)
    env = gym.make_vec(args.env_id, num_envs=args.num_envs)
    policy = REFERENCE_POLICIES[args.policy](env.single_action_space, seed=args.seed)
    with tqdm(total=args.episodes, desc=f"{args.policy} on {args.env_id}", unit="ep") as bar:
        stats = run_episodes(
            env, policy.act, args.episodes, seed=args.seed, on_episode=lambda: bar.update(1)
        )
    env.close()
    print(
        f"{args.env_id}  policy {args.policy}  episodes {args.episodes}  seed {args.seed}\n"
        f"steps  mean {stats.lengths.mean():.2f}  std {stats.lengths.std():.2f}\n"
        f"return mean {stats.returns.mean():.2f}  std {stats.returns.std():.2f}"
    )
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pb-bench", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    envs = commands.add_parser("envs", help="list the registered envs")
    envs.set_defaults(run=cmd_envs)
    rollout = commands.add_parser("rollout", help="run episodes of a policy on a vector env")
    rollout.add_argument("env_id", type=_env_id)
    rollout.add_argument("--policy", default="random", choices=sorted(REFERENCE_POLICIES))
    rollout.add_argument("--episodes", type=_positive_int, default=100)
    rollout.add_argument("--seed", type=_seed, default=0)
    rollout.add_argument("--num-envs", type=_positive_int, default=50)
    rollout.set_defaults(run=cmd_rollout)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
