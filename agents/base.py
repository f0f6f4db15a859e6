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

import json
import os
import tempfile
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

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

    @abstractmethod
    def get_params(self) -> dict[str, Any]:
        """The constructor's arguments, as given (JSON-serialisable)."""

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
        """Actions for a batch: greedy, or drawn from the policy with ``rng``."""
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
