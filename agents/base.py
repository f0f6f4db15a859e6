"""The interface every learner of ``agents`` implements, scikit-learn style.

- The constructor's keyword arguments are the hyperparameters, with the paper's
  defaults; ``get_params()`` returns them.
- ``learn(env, iterations, seed, callback)`` runs the paper's loop (``protocol.md``: an
  iteration samples m trajectories with the exploring policy, then updates once) and
  returns the per-iteration :class:`IterationRecord` history. ``env`` is a registered
  env id or a gymnasium ``VectorEnv``; ``callback(record, learner)`` is called after
  every iteration.
- ``action_probabilities(observations)`` is the policy as sampled (exploration
  included) on a batch; ``act(observations, deterministic)`` draws from it, or takes the
  greedy action when ``deterministic``.
- ``save(path)`` / ``load(path)`` round-trip exactly: the loaded learner gives the same
  action probabilities on any input. Files are JSON, written to a temporary name and
  renamed, so a crash never leaves half a file.
"""

from __future__ import annotations

import inspect
import json
import os
import tempfile
import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from agents.sampling import Trajectory, make_vector_env, sample_trajectories

FORMAT_VERSION = 1


@dataclass(frozen=True)
class IterationRecord:
    """One iteration of a learner's training curve (``protocol.md``, curve 1).

    ``mean_steps`` / ``std_steps`` are over the m trajectories sampled this iteration
    (steps to goal, the horizon when the goal was not reached); ``env_steps`` counts
    every environment step used so far; ``wall_time`` is seconds since ``learn``
    started; the ``time_*`` fields split this iteration's time.
    """

    iteration: int
    env_steps: int
    mean_steps: float
    std_steps: float
    mean_return: float
    std_return: float
    mean_trajectory_reward: float
    goal_rate: float
    wall_time: float
    time_sampling: float = 0.0
    time_labels: float = 0.0
    time_fit: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def iteration_record(
    iteration: int,
    trajectories: list[Trajectory],
    env_steps: int,
    wall_time: float,
    time_sampling: float = 0.0,
    time_labels: float = 0.0,
    time_fit: float = 0.0,
) -> IterationRecord:
    """The record of one iteration; ``env_steps`` already counts these trajectories."""
    lengths = np.array([t.length for t in trajectories])
    returns = np.array([t.total_return for t in trajectories])
    return IterationRecord(
        iteration=iteration,
        env_steps=env_steps,
        mean_steps=float(lengths.mean()),
        std_steps=float(lengths.std()),
        mean_return=float(returns.mean()),
        std_return=float(returns.std()),
        mean_trajectory_reward=float(np.mean([t.trajectory_reward for t in trajectories])),
        goal_rate=float(np.mean([t.reached_goal for t in trajectories])),
        wall_time=wall_time,
        time_sampling=time_sampling,
        time_labels=time_labels,
        time_fit=time_fit,
    )


Callback = Callable[[IterationRecord, "Learner"], None]


def check_seed(seed: Any) -> int:
    """A run's seed must be a non-negative Python or numpy int."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise TypeError(f"invalid seed {seed!r}: expected a non-negative int")
    return int(seed)


def check_positive_int(name: str, value: Any, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise ValueError(f"invalid {name} {value!r}: expected an int >= {minimum}")
    return int(value)


def check_number(name: str, value: Any, low: float, high: float = np.inf, open_low=False) -> float:
    ok = isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool)
    ok = ok and (value > low if open_low else value >= low) and value <= high
    if not ok:
        bound = f"> {low}" if open_low else f">= {low}"
        rest = f" and <= {high}" if np.isfinite(high) else ""
        raise ValueError(f"invalid {name} {value!r}: expected a number {bound}{rest}")
    return float(value)


def check_choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise ValueError(f"invalid {name} {value!r}: expected one of {', '.join(choices)}")
    return value


def write_json_atomically(path: str | os.PathLike, document: dict[str, Any]) -> None:
    """Write JSON to a temporary file beside ``path``, then rename it into place."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.name}.", suffix=".tmp"
    )
    try:
        with os.fdopen(handle, "w") as stream:
            json.dump(document, stream)
        os.replace(temporary, target)
    except BaseException:
        os.unlink(temporary)
        raise


def read_learner_document(path: str | os.PathLike) -> dict[str, Any]:
    try:
        with open(path) as stream:
            document = json.load(stream)
    except json.JSONDecodeError as error:
        raise ValueError(f"invalid learner file {str(path)!r}: not JSON ({error})") from None
    if not isinstance(document, dict) or "learner" not in document or "params" not in document:
        raise ValueError(
            f"invalid learner file {str(path)!r}: expected 'learner' and 'params' keys"
        )
    if document.get("format_version") != FORMAT_VERSION:
        raise ValueError(
            f"invalid learner file {str(path)!r}: format_version "
            f"{document.get('format_version')!r}, expected {FORMAT_VERSION}"
        )
    return document


class Learner(ABC):
    """The common interface (see the module docstring)."""

    name: ClassVar[str]
    data_arguments: ClassVar[tuple[str, ...]] = ()
    """Constructor arguments that are data, not hyperparameters: left out of get_params."""

    def get_params(self) -> dict[str, Any]:
        """The constructor's hyperparameters, read back from the attributes of their names."""
        names = inspect.signature(type(self).__init__).parameters
        return {
            name: getattr(self, name)
            for name in names
            if name != "self" and name not in self.data_arguments
        }

    @staticmethod
    def _trained(model: Any) -> Any:
        """The learned model, or the one-line error of a learner that has none yet."""
        if model is None:
            raise RuntimeError("the learner has no policy yet: call learn() or load() first")
        return model

    def _begin_run(
        self, env: Any, iterations: Any, seed: Any, num_envs: int, streams: int
    ) -> tuple[Any, int, int, list[np.random.Generator]]:
        """What every ``learn`` starts with: checked arguments, the env, the run's seeds.

        Returns ``(vector env, iterations, the env's first reset seed, generators)``:
        the run's seed splits (``numpy.random.SeedSequence``, ``protocol.md``) into the
        env's stream, the action-sampling stream (also the default of :meth:`act`) and
        ``streams`` more for the learner's own draws.
        """
        seed = check_seed(seed)
        iterations = check_positive_int("iterations", iterations)
        env = make_vector_env(env, num_envs)
        env_seed, action_seeds, *own_seeds = np.random.SeedSequence(seed).spawn(2 + streams)
        self._default_rng = np.random.default_rng(action_seeds)
        generators = [self._default_rng] + [np.random.default_rng(s) for s in own_seeds]
        return env, iterations, int(env_seed.generate_state(1)[0]), generators

    @abstractmethod
    def learn(
        self, env: Any, iterations: int, seed: int, callback: Callback | None = None
    ) -> list[IterationRecord]:
        """Train; return the per-iteration history."""

    @abstractmethod
    def action_probabilities(self, observations: np.ndarray) -> np.ndarray:
        """The policy as sampled, shape ``(n, n_actions)``."""

    @abstractmethod
    def greedy_actions(self, observations: np.ndarray) -> np.ndarray:
        """The policy's most preferred action for every observation."""

    @abstractmethod
    def _state(self) -> dict[str, Any]:
        """The learned state, JSON-serialisable, for :meth:`save`."""

    @abstractmethod
    def _restore(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`_state`."""

    def act(
        self,
        observations: np.ndarray,
        deterministic: bool = False,
        rng: np.random.Generator | None = None,
    ) -> np.ndarray:
        """Actions for a batch: greedy, or drawn from the policy with ``rng``.

        Without ``rng`` the draws continue the run's action stream after ``learn``, and
        come from a generator seeded with 0 after ``load``, so they are reproducible.
        """
        observations = np.asarray(observations, dtype=np.float64)
        if deterministic:
            return self.greedy_actions(observations)
        if rng is None:
            rng = self._act_rng()
        probabilities = self.action_probabilities(observations)
        cumulative = np.cumsum(probabilities, axis=1)
        u = rng.random(len(observations))[:, None] * cumulative[:, -1:]
        return np.minimum((u >= cumulative).sum(axis=1), probabilities.shape[1] - 1)

    def _act_rng(self) -> np.random.Generator:
        if getattr(self, "_default_rng", None) is None:
            self._default_rng = np.random.default_rng(0)
        return self._default_rng

    def save(self, path: str | os.PathLike) -> None:
        write_json_atomically(
            path,
            {
                "format_version": FORMAT_VERSION,
                "learner": self.name,
                "params": self.get_params(),
                "state": self._state(),
            },
        )

    @classmethod
    def load(cls, path: str | os.PathLike) -> Learner:
        document = read_learner_document(path)
        if document["learner"] != cls.name:
            raise ValueError(
                f"invalid learner file {str(path)!r}: holds {document['learner']!r}, "
                f"not {cls.name!r} (use agents.load to dispatch on the name)"
            )
        learner = cls(**document["params"])
        learner._restore(document["state"])
        return learner


class BatchLearner(Learner):
    """A learner whose iteration samples m trajectories, then updates once (``protocol.md``).

    Subclasses give ``n_trajectories``, the number ``random_streams`` of generators
    they draw from besides action sampling, and three methods: ``_start(env, rngs)``
    (before the first iteration), ``_sampling_policy(states)`` (for
    :func:`agents.sampling.sample_trajectories`) and ``_update(sampled)``, which
    returns the seconds it spent on labels and on fitting.
    """

    n_trajectories: int
    random_streams: ClassVar[int] = 0

    @abstractmethod
    def _start(self, env: Any, rngs: list[np.random.Generator]) -> None:
        """Set up the model for ``env``."""

    @abstractmethod
    def _sampling_policy(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(behaviour probabilities, preferences) of live states, each ``(n, n_actions)``."""

    @abstractmethod
    def _update(self, sampled: list[Any]) -> tuple[float, float]:
        """Learn from this iteration's trajectories; return (label seconds, fit seconds)."""

    def learn(
        self, env: Any, iterations: int, seed: int, callback: Callback | None = None
    ) -> list[IterationRecord]:
        env, iterations, reset_seed, rngs = self._begin_run(
            env, iterations, seed, self.n_trajectories, self.random_streams
        )
        self._start(env, rngs[1:])
        history: list[IterationRecord] = []
        env_steps = 0
        started = time.perf_counter()
        for iteration in range(1, iterations + 1):
            clock = time.perf_counter()
            sampled = sample_trajectories(
                env, self._sampling_policy, self.n_trajectories, rngs[0],
                seed=reset_seed if iteration == 1 else None,
            )
            time_sampling = time.perf_counter() - clock
            time_labels, time_fit = self._update(sampled)
            env_steps += sum(t.length for t in sampled)
            record = iteration_record(
                iteration, sampled, env_steps, time.perf_counter() - started,
                time_sampling=time_sampling, time_labels=time_labels, time_fit=time_fit,
            )
            history.append(record)
            if callback is not None:
                callback(record, self)
        return history
