"""The held-out evaluation (``protocol.md``, curve 2): one definition for every row of the
leaderboard, the learners' cells, the reference controllers and ``pb-bench evaluate``.

An evaluation runs ``episodes`` episodes of a policy on a fresh vector env of
``episodes`` rows (:func:`pb_bench.running.envs.evaluation_env`: the paper protocol's starts,
``fixed_start`` off, even for a policy trained under the authors' protocol), one episode
per row, reset with the evaluation seed (``leaderboard.toml``: 1,000,000, a seed no
training run resets with), so every policy meets the same starts (and, in Ms. Pac-Man,
the same ghost generator). Two modes:

- ``greedy`` (the headline; ``protocol.md``): the deterministic policy, the mode of a
  learned policy (:meth:`agents.policy.Policy.greedy`: the greedy action, the Gaussian
  mean). Where several actions share the maximal preference, one of them is taken
  uniformly at random by a uniform from the episode's own tie generator
  (:class:`EpisodeTies`: episode k, the k-th row, has the seed ``seed + k``, the
  protocol's reserved seed of the k-th evaluation episode), never from a training
  stream, so no learner is scored on the accident of which action is listed first and
  episode k's ties do not depend on how many episodes run beside it. The fraction of
  the greedy decisions that were ties is recorded (``tie_fraction``). A user's agent that
  draws (``pb-bench evaluate``) gets :func:`tie_generator` of the evaluation seed as its
  ``rng`` in this mode;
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
in row order; a learner's greedy result adds ``"tie_fraction"``, the share of its
decisions that were ties (a controller's or a user's agent's has none: the bench does
not see their preferences).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from agents.episodes import Decide, run_episodes
from agents.policy import Policy
from pb_bench.running.controllers import make_controller
from pb_bench.running.envs import evaluation_env
from pb_core.checks import check_positive_int, check_seed
from pb_core.seeds import seed_int, split_seed
from pb_core.trajectory import Trajectory
from pb_envs import episode_scoring

MODES = ("greedy", "stochastic")

METRIC_NAMES = {"steps_to_goal": "steps_to_goal", "hovering_steps": "hovering_steps",
                "score": "game_score"}
"""The result files' name of each env scoring metric (:mod:`pb_core.scoring`)."""

TIE_STREAM = 1
"""The spawn key of a tie generator under its episode's seed (module docstring): the
stochastic mode's action seed is the evaluation seed's child 0, so the two never share
a stream, and no env draws from either."""

TIE_BLOCK = 256
"""Uniforms drawn at a time from each episode's tie generator (a block per episode, not
one call per decision; the stream is the same)."""


def tie_generator(episode_seed: int) -> np.random.Generator:
    """The generator that breaks the greedy ties of the episode reset with ``episode_seed``."""
    return np.random.default_rng(
        np.random.SeedSequence(check_seed(episode_seed), spawn_key=(TIE_STREAM,))
    )


class EpisodeTies:
    """The greedy mode's tie-breaks of an evaluation of ``episodes`` episodes reset with
    ``seed``, one episode per row (module docstring): row k draws its uniforms, in order,
    from :func:`tie_generator` of ``seed + k``; :meth:`record` counts the decisions and
    the ties among them."""

    def __init__(self, seed: int, episodes: int):
        seed, episodes = check_seed(seed), check_positive_int("episodes", episodes)
        self.seed = seed
        self._generators = [tie_generator(seed + k) for k in range(episodes)]
        self._blocks = np.stack([g.random(TIE_BLOCK) for g in self._generators])
        self._used = np.zeros(episodes, dtype=np.int64)
        self.decisions = 0
        self.ties = 0

    def uniforms(self, rows: np.ndarray) -> np.ndarray:
        """The next uniform of each of ``rows``' episodes."""
        rows = np.asarray(rows, dtype=np.int64)
        for row in rows[self._used[rows] == TIE_BLOCK]:
            self._blocks[row] = self._generators[row].random(TIE_BLOCK)
            self._used[row] = 0
        drawn = self._blocks[rows, self._used[rows]]
        self._used[rows] += 1
        return drawn

    def record(self, tied: np.ndarray) -> None:
        self.decisions += len(tied)
        self.ties += int(np.count_nonzero(tied))

    @property
    def fraction(self) -> float | None:
        """The share of the recorded decisions that were ties (None: none recorded)."""
        return self.ties / self.decisions if self.decisions else None


MakeDecide = Callable[[Any, str, int, EpisodeTies], Decide]
"""(the evaluation env, the mode, the action seed, the greedy mode's tie-breaks) → the
policy's ``decide`` for :func:`agents.episodes.run_episodes`. A ``decide`` that breaks
ties with :meth:`EpisodeTies.uniforms` records them with :meth:`EpisodeTies.record`."""


def metric_of(env_id: str) -> tuple[str, bool]:
    """(the metric's name in the result files, whether higher is better) of the env id,
    read from its registration without building an env (:func:`pb_envs.episode_scoring`;
    an env's keywords do not change how it is scored)."""
    scoring = episode_scoring(env_id)
    return METRIC_NAMES[scoring.metric], scoring.higher_is_better


def action_seed(seed: int) -> int:
    """The seed of the actions' generator of an evaluation reset with ``seed``."""
    return seed_int(split_seed(seed, 1)[0])


def summary(trajectories: Sequence[Trajectory]) -> dict[str, Any]:
    """``{"mean", "per_episode"}`` of the episodes' headline metric."""
    values = [float(t.headline) for t in trajectories]
    return {"mean": float(np.mean(values)), "per_episode": values}


def greedy_summary(trajectories: Sequence[Trajectory], ties: EpisodeTies) -> dict[str, Any]:
    """:func:`summary`, with the tie fraction when the policy recorded its decisions."""
    result = summary(trajectories)
    if ties.fraction is not None:
        result["tie_fraction"] = ties.fraction
    return result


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
    seed = check_seed(seed)
    for mode in modes:
        env = evaluation_env(env_id, env_kwargs, episodes)
        try:
            ties = EpisodeTies(seed, episodes)
            decide = make_decide(env, mode, action_seed(seed), ties)
            played = run_episodes(env, decide, episodes, seed=seed)
            results[mode] = greedy_summary(played, ties) if mode == "greedy" else summary(played)
        finally:
            env.close()
    return results


def learner_policy(policy: Policy) -> MakeDecide:
    """A learned policy (:class:`agents.policy.Policy`, or any object with its ``greedy``
    and ``act``: a learner too): its mode with the episodes' tie-breaks (recorded), or
    ``act`` drawing from a fresh generator."""

    def make_decide(env: Any, mode: str, seed: int, ties: EpisodeTies) -> Decide:
        if mode == "greedy":

            def greedy(states: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, None, None]:
                actions, tied = policy.greedy(states, ties.uniforms(rows))
                ties.record(tied)
                return actions, None, None

            return greedy
        rng = np.random.default_rng(seed)
        return lambda states, rows: (policy.act(states, deterministic=False, rng=rng), None, None)

    return make_decide


def controller_policy(name: str, env_id: str) -> MakeDecide:
    """The reference controller ``name``, built on the evaluation env with the action seed."""

    def make_decide(env: Any, mode: str, seed: int, ties: EpisodeTies) -> Decide:
        controller = make_controller(name, env_id, env, seed)
        deterministic = mode == "greedy"
        return lambda states, rows: (
            controller.act(states, deterministic=deterministic, rows=rows), None, None
        )

    return make_decide
