"""First-level scores of the reference Ms. Pac-Man controllers against random ghosts, and
where their points come from.

``--games`` games per controller (1,000 by default, as in the spec), all played at once
on one batched engine through the envs' own step function (``decision="tick"``),
seeded from ``--seed``. Controllers are named as in
``pb_envs.pacman.controllers.CONTROLLERS``.

Table 1, per controller: mean ± sd of the final score, the standard error of the mean,
the share of levels cleared, the mean number of ticks, and the original simulator's
figure from ``shared/specs/pacman.md`` (about 500 for random moves; about 2,750 and 85%
cleared for the greedy pill eater) with the gap in standard errors, the peer
measurement of this benchmark.

Table 2, the score breakdown, means per game: pills (of 220) and power pills (of 4)
eaten, ghosts eaten in all and at each multiplier (200, 400, 800, 1600 points), lives
lost, ticks, levels cleared, and the share of the score from ghosts. The events are
counted tick by tick; that 10·pills + 50·power pills + the ghosts' points add up to
every game's final score is checked.

    python benchmarks/pacman_reference_scores.py [--games 1000] [--seed 0]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pb_envs.pacman.controllers import CONTROLLERS, play_games
from pb_envs.pacman.env import PacManVectorEnv
from pb_envs.pacman.maze import maze
from pb_envs.pacman.state import GHOST_SCORE, PILL_SCORE, POWER_PILL_SCORE, GameState

SIMULATOR = {"random": (500, None), "greedy": (2750, 0.85)}
MULTIPLIERS = (1, 2, 4, 8)
"""The ghost multipliers a ghost can be eaten at: four ghosts per power pill at most."""


class ScoreBreakdown:
    """Per game, the events of every tick (an ``on_tick`` observer of ``play_games``)."""

    def __init__(self, games: int):
        self.pills = np.zeros(games, dtype=np.int64)
        self.power_pills = np.zeros(games, dtype=np.int64)
        self.ghosts_at = np.zeros((games, len(MULTIPLIERS)), dtype=np.int64)
        self.lives_lost = np.zeros(games, dtype=np.int64)

    def __call__(
        self,
        rows: np.ndarray,
        before: GameState,
        after: GameState,
        rewards: np.ndarray,
        life_lost: np.ndarray,
    ) -> None:
        is_power = maze().is_power
        power = before.pills[:, :-1][:, is_power].sum(axis=1) - after.pills[:, :-1][
            :, is_power
        ].sum(axis=1)
        pills = before.pills_left - after.pills_left - power
        self.pills[rows] += pills
        self.power_pills[rows] += power
        self.lives_lost[rows] += life_lost
        # The ghosts' points this tick are 200·base·(2^k - 1) for k ghosts eaten from the
        # multiplier ``base`` (1 after a power pill of this tick, else the multiplier at
        # the start of the tick): the k-th ghost is eaten at base·2^(k-1).
        ghost_points = rewards - PILL_SCORE * pills - POWER_PILL_SCORE * power
        base = np.where(power > 0, 1, before.multiplier)
        eaten = np.log2(ghost_points // (GHOST_SCORE * base) + 1).round().astype(np.int64)
        if np.any(GHOST_SCORE * base * (2**eaten - 1) != ghost_points):
            raise AssertionError("a tick's reward is not pills plus whole ghost scores")
        for k in range(1, len(MULTIPLIERS) + 1):
            at = np.searchsorted(MULTIPLIERS, base * 2 ** (k - 1))
            got = eaten >= k
            np.add.at(self.ghosts_at, (rows[got], at[got]), 1)

    def ghost_points(self) -> np.ndarray:
        return self.ghosts_at @ (GHOST_SCORE * np.array(MULTIPLIERS))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    # Seeds 0-3 for the controllers (the deterministic ones ignore theirs), 4-7 for
    # the ghosts of their games.
    seeds = np.random.SeedSequence(args.seed).spawn(8)
    env = PacManVectorEnv(args.games)  # the env they are built for; play_games needs no env
    controllers = {
        name: controller(env, seed=seeds[index])
        for index, (name, controller) in enumerate(CONTROLLERS.items())
    }
    print(
        f"{'controller':<20} {'score mean ± sd':>18} {'s.e.':>6} {'cleared':>8} "
        f"{'ticks':>7} {'simulator':>16} {'gap/s.e.':>9} {'s':>6}"
    )
    breakdowns = {}
    for index, (name, controller) in enumerate(controllers.items()):
        began = time.perf_counter()
        breakdown = ScoreBreakdown(args.games)
        final = play_games(
            controller, args.games, np.random.default_rng(seeds[4 + index]), on_tick=breakdown
        )
        seconds = time.perf_counter() - began
        total = PILL_SCORE * breakdown.pills + POWER_PILL_SCORE * breakdown.power_pills
        if not np.array_equal(total + breakdown.ghost_points(), final.score):
            raise AssertionError(f"{name}: the breakdown does not add up to the final scores")
        breakdowns[name] = (breakdown, final)
        scores = final.score.astype(np.float64)
        mean, sd = scores.mean(), scores.std(ddof=1)
        se = sd / np.sqrt(len(scores))
        cleared = float(np.mean(final.pills_left == 0))
        ticks = float(final.level_tick.mean())
        reference, gap = f"{'-':>16}", f"{'-':>9}"
        if name in SIMULATOR:
            ref_mean, ref_cleared = SIMULATOR[name]
            reference = f"~{ref_mean:,}" + (f", ~{ref_cleared:.0%}" if ref_cleared else "")
            reference, gap = f"{reference:>16}", f"{(mean - ref_mean) / se:9.1f}"
        print(
            f"{name:<20} {f'{mean:,.0f} ± {sd:,.0f}':>18} {se:6.1f} {cleared:8.1%} "
            f"{ticks:7.0f} {reference} {gap} {seconds:6.1f}"
        )
    print(f"\nScore breakdown, means per game ({args.games} games each)")
    print(
        f"{'controller':<20} {'score':>7} {'pills':>6} {'power':>6} {'ghosts':>7} "
        f"{'x200':>5} {'x400':>5} {'x800':>5} {'x1600':>6} {'lives lost':>11} "
        f"{'ticks':>6} {'cleared':>8} {'from ghosts':>12}"
    )
    for name, (breakdown, final) in breakdowns.items():
        at = breakdown.ghosts_at.mean(axis=0)
        ghost_share = breakdown.ghost_points().sum() / max(final.score.sum(), 1)
        print(
            f"{name:<20} {final.score.mean():7,.0f} {breakdown.pills.mean():6.1f} "
            f"{breakdown.power_pills.mean():6.2f} {breakdown.ghosts_at.sum(axis=1).mean():7.2f} "
            f"{at[0]:5.2f} {at[1]:5.2f} {at[2]:5.2f} {at[3]:6.2f} "
            f"{breakdown.lives_lost.mean():11.2f} {final.level_tick.mean():6.0f} "
            f"{np.mean(final.pills_left == 0):8.1%} {ghost_share:12.1%}"
        )


if __name__ == "__main__":
    main()
