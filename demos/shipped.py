"""The shipped demonstrations: 10 first-level Ms. Pac-Man episodes, ``demos.SHIPPED_DEMOS``.

The paper (section 4.4) gave PolicyBoost 10 trajectories of a starter-level human.
Nobody can play them here, so these are scripted and labelled so (``source`` says it,
and ``details`` holds the recipe): the simulator's rule-based starter player
(:class:`pb_envs.pacman.controllers.StarterController`) made imperfect by wrong turns.
At every decision point (the start, a junction, standing still, after a lost life: the
points where a ``decision="junction"`` env asks, :mod:`demos.junction`), with
probability :data:`WRONG_TURN_PROBABILITY` she takes a uniformly random one of the five
moves instead of the starter's, and holds it until the next decision point, fleeing
nothing on the way, as a person who pressed the wrong key does. (A random move on
single ticks barely hurts: the starter corrects it on the next tick, and the games stay
within 5% of the starter's score.) The stored probability of a move is its chance
under this rule given whether a wrong turn is being held: at a decision point
(1 - p)·[move is the starter's] + p/5, elsewhere 1.

Everything is seeded from :data:`SEED`: ``SeedSequence(SEED)`` spawns the reset seeds of
the episodes and the controller's generator, so :func:`scripted_episodes` makes the same
episodes every time, and ``python -m demos.shipped`` rewrites the file (``--check``
only compares) and prints their scores. Record your own with ``python -m demos.record``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import pb_envs
from demos import SHIPPED_DEMOS
from demos.format import Episode, read, save
from demos.scripted import scripted_episode
from pb_envs.pacman.controllers import StarterController
from pb_envs.pacman.play import ends_junction_step

EPISODES = 10
SEED = 2012
WRONG_TURN_PROBABILITY = 0.2
N_MOVES = 5


def source_label(probability: float) -> str:
    return (
        f"scripted, not human: the starter controller with a wrong turn (a random move "
        f"held to the next decision point) with probability {probability} per decision point"
    )


class WrongTurns:
    """The imperfect starter player's choice of move (module docstring), a ``choose`` of
    :func:`demos.scripted.scripted_episode`."""

    def __init__(self, rng: np.random.Generator, probability: float):
        self.rng, self.probability = rng, probability
        self.starter: StarterController | None = None
        self.wrong_turn: int | None = None

    def __call__(
        self, observation: np.ndarray, info: dict[str, Any], env: gym.Env
    ) -> tuple[int, float]:
        if self.starter is None:
            self.starter = StarterController(env)
        game = env.unwrapped.game
        rule = int(self.starter.moves(game)[0])
        # A decision point: the start (the reset's info has no life_lost), or the last
        # tick ended a junction step.
        at_decision = "life_lost" not in info or bool(
            ends_junction_step(game, np.array([info["life_lost"]]))[0]
        )
        if not at_decision:
            return (rule if self.wrong_turn is None else self.wrong_turn), 1.0
        random_move = self.rng.random() < self.probability
        self.wrong_turn = int(self.rng.integers(N_MOVES)) if random_move else None
        move = rule if self.wrong_turn is None else self.wrong_turn
        return move, (1 - self.probability) * (move == rule) + self.probability / N_MOVES


def scripted_episodes(
    episodes: int = EPISODES, seed: int = SEED, probability: float = WRONG_TURN_PROBABILITY
) -> list[Episode]:
    """``episodes`` first-level games of the imperfect starter player (module docstring)."""
    env_seeds, controller_seed = np.random.SeedSequence(seed).spawn(2)
    reset_seeds = np.random.default_rng(env_seeds).integers(0, 2**31 - 1, size=episodes)
    rng = np.random.default_rng(controller_seed)
    details = {
        "controller": "starter",
        "wrong_turn_probability": probability,
        "seed": seed,
        "made_by": "demos.shipped.scripted_episodes",
    }
    return [
        scripted_episode(
            pb_envs.PACMAN_ID, WrongTurns(rng, probability), int(reset_seed),
            source_label(probability), {"decision": "tick"}, details,
        )
        for reset_seed in reset_seeds.tolist()
    ]


def describe(episodes: list[Episode]) -> str:
    """One line per episode (score, ticks, how it ended) and the mean score."""
    lines = [
        f"episode {k}: score {e.score:6.0f}  ticks {e.length:4d}  "
        f"{'level cleared' if e.goal_reached else 'game over' if e.terminated else 'time up'}"
        for k, e in enumerate(episodes)
    ]
    scores = np.array([e.score for e in episodes])
    lines.append(f"mean score {scores.mean():.0f} (sd {scores.std(ddof=1):.0f}), source: "
                 f"{episodes[0].source}")
    return "\n".join(lines)


def _same_episodes(a: list[Episode], b: list[Episode]) -> bool:
    """The same recordings: every field and array (the package version aside)."""
    fields = ("env_id", "env_kwargs", "seed", "source", "score", "terminated", "truncated",
              "goal_reached", "details")
    return len(a) == len(b) and all(
        all(getattr(x, name) == getattr(y, name) for name in fields)
        and all(
            np.array_equal(getattr(x, name), getattr(y, name))
            for name in ("actions", "rewards", "probabilities")
        )
        for x, y in zip(a, b, strict=True)
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m demos.shipped", description="Regenerate the shipped demonstrations."
    )
    parser.add_argument("--check", action="store_true",
                        help="compare with the shipped file instead of rewriting it")
    parser.add_argument("--out", type=Path, default=SHIPPED_DEMOS)
    args = parser.parse_args(argv)
    episodes = scripted_episodes()
    print(describe(episodes))
    if args.check:
        same = _same_episodes(read(args.out), episodes)
        print(f"{args.out}: {'identical to' if same else 'DIFFERS from'} a fresh regeneration")
        return 0 if same else 1
    save(args.out, episodes)
    print(f"wrote {args.out} ({args.out.stat().st_size:,} bytes)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
