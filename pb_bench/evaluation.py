"""The held-out evaluation (``protocol.md``, curve 2): one definition for every row of the
leaderboard, the learners' cells, the reference controllers and ``pb-bench evaluate``.

An evaluation runs ``episodes`` episodes of a policy on a fresh vector env of
``episodes`` rows (:func:`pb_bench.envs.evaluation_env`: the paper protocol's starts,
``fixed_start`` off, even for a policy trained under the authors' protocol), one episode
per row, reset with the evaluation seed (``leaderboard.toml``: 1,000,000, a seed no
training run resets with), so every policy meets the same starts (and, in Ms. Pac-Man,
the same ghost generator). Two modes:

- ``greedy`` (the headline; ``protocol.md``): the deterministic policy, a learner's
  ``act(observations, deterministic=True)`` (the greedy action, the Gaussian mean);
- ``stochastic``: the policy as sampled, ``act(observations, deterministic=False,
  rng=...)`` with a generator made afresh for each evaluation.

The stochastic mode's generator is ``numpy.random.default_rng(action_seed)`` with
``action_seed`` drawn from ``numpy.random.SeedSequence(seed).spawn(1)[0]``, not
``default_rng(seed)``: the env's own generator *is* ``default_rng(seed)`` (Gymnasium
seeds ``np_random`` that way), so the actions would replay the env's random numbers. A
random controller draws from the same action seed. Controllers are built on the
evaluation env itself (Ms. Pac-Man's read its games) and are told which rows a batch is
of (``rows``).

Each mode's result is ``{"mean": ..., "per_episode": [...]}`` of the env's headline
metric (:mod:`pb_core.scoring`: steps to goal, hovering steps, game score), the episodes
in row order.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from agents.base import Learner
from agents.episodes import Decide, run_episodes
from pb_bench.controllers import make_controller
from pb_bench.envs import evaluation_env
from pb_core.checks import check_positive_int, check_seed
from pb_core.scoring import scoring_of
from pb_core.trajectory import Trajectory

MODES = ("greedy", "stochastic")

METRIC_NAMES = {"steps_to_goal": "steps_to_goal", "hovering_steps": "hovering_steps",
                "score": "game_score"}
"""The result files' name of each env scoring metric (:mod:`pb_core.scoring`)."""

MakeDecide = Callable[[Any, str, int], Decide]
"""(the evaluation env, the mode, the action seed) → the policy's ``decide`` for
:func:`agents.episodes.run_episodes`."""


def metric_of(env_id: str, env_kwargs: dict[str, Any]) -> tuple[str, bool]:
    """(the metric's name in the result files, whether higher is better) of the env."""
    env = evaluation_env(env_id, env_kwargs, 1)
    scoring = scoring_of(env)
    env.close()
    return METRIC_NAMES[scoring.metric], scoring.higher_is_better


def action_seed(seed: int) -> int:
    """The seed of the actions' generator of an evaluation reset with ``seed``."""
    child = np.random.SeedSequence(check_seed(seed)).spawn(1)[0]
    return int(child.generate_state(1)[0])


def summary(trajectories: Sequence[Trajectory]) -> dict[str, Any]:
    """``{"mean", "per_episode"}`` of the episodes' headline metric."""
    values = [float(t.headline) for t in trajectories]
    return {"mean": float(np.mean(values)), "per_episode": values}


def evaluate(
    env_id: str,
    env_kwargs: dict[str, Any],
    episodes: int,
    seed: int,
    make_decide: MakeDecide,
    modes: Sequence[str] = MODES,
) -> dict[str, dict[str, Any]]:
    """The evaluation of a policy in each of ``modes`` (module docstring), by mode."""
    episodes = check_positive_int("episodes", episodes)
    results = {}
    for mode in modes:
        env = evaluation_env(env_id, env_kwargs, episodes)
        try:
            decide = make_decide(env, mode, action_seed(seed))
            results[mode] = summary(run_episodes(env, decide, episodes, seed=check_seed(seed)))
        finally:
            env.close()
    return results


def learner_policy(learner: Learner) -> MakeDecide:
    """A trained learner's policy: greedy ``act``, or ``act`` drawing from a fresh generator."""

    def make_decide(env: Any, mode: str, seed: int) -> Decide:
        if mode == "greedy":
            return lambda states, rows: (learner.act(states, deterministic=True), None, None)
        rng = np.random.default_rng(seed)
        return lambda states, rows: (learner.act(states, deterministic=False, rng=rng), None, None)

    return make_decide


def controller_policy(name: str, env_id: str) -> MakeDecide:
    """The reference controller ``name``, built on the evaluation env with the action seed."""

    def make_decide(env: Any, mode: str, seed: int) -> Decide:
        controller = make_controller(name, env_id, env, seed)
        deterministic = mode == "greedy"
        return lambda states, rows: (
            controller.act(states, deterministic=deterministic, rows=rows), None, None
        )

    return make_decide
