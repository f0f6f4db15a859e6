"""First-level scores of the reference Ms. Pac-Man controllers against random ghosts.

``--games`` games per controller (1,000 by default, as in the spec), all played at once
on one batched engine through the envs' own step function (``decision="tick"``),
seeded from ``--seed``. Printed per controller: mean ± sd of the final score, the
standard error of the mean, the share of levels cleared, the mean number of ticks,
and the original simulator's figure from ``shared/specs/pacman.md`` (about 500 for
random moves; about 2,750 and 85% cleared for the greedy pill eater) with the gap in
standard errors, the peer measurement of this benchmark. Controllers are named as in
``pb_envs.pacman.controllers.CONTROLLERS``.

    python benchmarks/pacman_reference_scores.py [--games 1000] [--seed 0]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pb_envs.pacman.controllers import CONTROLLERS, play_games
from pb_envs.pacman.env import PacManVectorEnv

SIMULATOR = {"random": (500, None), "greedy": (2750, 0.85)}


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
    for index, (name, controller) in enumerate(controllers.items()):
        began = time.perf_counter()
        final = play_games(controller, args.games, np.random.default_rng(seeds[4 + index]))
        seconds = time.perf_counter() - began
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


if __name__ == "__main__":
    main()
