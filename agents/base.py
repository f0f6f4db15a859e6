"""The interface every learner of ``agents`` implements, scikit-learn style.

- The constructor's keyword arguments are the hyperparameters, with the paper's
  defaults; ``get_params()`` returns them.
- ``learn(env, iterations, seed, callback)`` runs the paper's loop (``protocol.md``: an
  iteration samples m trajectories with the exploring policy, then updates once) and
  returns the per-iteration :class:`IterationRecord` history. ``env`` is a registered
  env id or a gymnasium ``VectorEnv`` of ``num_envs`` rows; ``callback(record, learner)``
  is called after every iteration, when ``learner.last_sample`` holds that iteration's
  sampled trajectories.
- A learner's policy is a :mod:`policy family <agents.policies>` over its preferences,
  ``learner.policy`` (:class:`agents.policy.Policy`), which acts, saves and loads on its
  own; the learner's acting delegates to it: ``behaviour_probabilities(observations)`` is
  β, the policy as sampled (exploration included), on a batch (discrete actions);
  ``act(observations, deterministic)`` draws from β, or takes the family's mode when
  ``deterministic``, a tie between actions of maximal preference broken uniformly at
  random (``protocol.md``); ``greedy(observations, tie_uniforms)`` gives that mode with
  the uniforms given and says which rows were ties.
- ``save(path)`` / ``load(path)`` round-trip exactly: the loaded learner gives the same
  probabilities on any input. Files are JSON, written atomically (:mod:`pb_core.files`);
  ``load`` checks every field first (:mod:`agents.learner_file`).

Random streams. The run's seed splits (:func:`pb_core.seeds.split_seed`, ``protocol.md``)
into the env's stream, the training action stream, the learner's own streams, and an
evaluation stream that ``act`` draws from when no generator is given. Acting never
touches a training stream, so a callback that evaluates the learner leaves its
training bit-identical.
"""

from __future__ import annotations

import inspect
import os
import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any, ClassVar

import numpy as np

from agents.episodes import make_vector_env, run_episodes
from agents.learner_file import (
    FORMAT_VERSION,
    Fields,
    file_error,
    read_learner_document,
    shown,
)
from agents.policies import PolicyFamily
from agents.policy import Policy, Preferences
from agents.spaces import check_box_observations
from pb_core.checks import check_positive_int, check_seed
from pb_core.files import write_json_atomically
from pb_core.seeds import seed_int, split_seed
from pb_core.trajectory import Trajectory


@dataclass(frozen=True)
class IterationRecord:
    """One iteration of a learner's training curve (``protocol.md``, curve 1).

    Over the m trajectories sampled this iteration: ``metric`` names the env's headline
    metric (:mod:`pb_core.scoring`) and ``mean_metric`` / ``std_metric`` are its mean and
    spread; ``mean_steps`` / ``std_steps`` the episode lengths (for the classic domains
    the same as the headline: steps to goal, the horizon when it was not reached);
    ``goal_rate`` the share that reached the goal. ``env_steps`` counts every
    environment step used so far; ``wall_time`` is seconds since ``learn`` started; the
    ``time_*`` fields split this iteration's time.
    """

    iteration: int
    env_steps: int
    metric: str
    mean_metric: float
    std_metric: float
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
    headlines = np.array([t.headline for t in trajectories])
    return IterationRecord(
        iteration=iteration,
        env_steps=env_steps,
        metric=trajectories[0].scoring.metric,
        mean_metric=float(headlines.mean()),
        std_metric=float(headlines.std()),
        mean_steps=float(lengths.mean()),
        std_steps=float(lengths.std()),
        mean_return=float(returns.mean()),
        std_return=float(returns.std()),
        mean_trajectory_reward=float(np.mean([t.trajectory_reward for t in trajectories])),
        goal_rate=float(np.mean([t.goal_reached for t in trajectories])),
        wall_time=wall_time,
        time_sampling=time_sampling,
        time_labels=time_labels,
        time_fit=time_fit,
    )


Callback = Callable[[IterationRecord, "Learner"], None]


class Learner(ABC):
    """The common interface (see the module docstring).

    A subclass gives ``n_trajectories`` (m), the number ``random_streams`` of generators
    it draws from besides action sampling, its policy family ``family``, and:
    ``_start(env, rngs)`` (set up the model for ``env`` before the first iteration),
    ``_iteration(env, rng, reset_seed)`` (one iteration), ``_preference_model()`` (what
    the family reads, whose ``values(states)`` are the preferences; with the family, the
    learner's :attr:`policy`), ``_state()`` / ``_restore(state)`` (persistence).
    """

    name: ClassVar[str]
    data_arguments: ClassVar[tuple[str, ...]] = ()
    """Constructor arguments that are data, not hyperparameters: left out of get_params."""
    random_streams: ClassVar[int] = 0
    n_trajectories: int
    family: PolicyFamily
    observation_shape: tuple[int, ...] | None = None
    """The shape of one observation of the env the learner was trained on."""
    last_sample: list[Trajectory] | None = None
    """The trajectories sampled in the latest iteration of ``learn`` (what the callback
    reads, e.g. for the sample's expected reward); None before the first iteration."""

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

    # ----- training ----------------------------------------------------------------

    @property
    def num_envs(self) -> int:
        """Rows of the vector env ``learn`` runs on: m, all sampled in lockstep."""
        return self.n_trajectories

    def learn(
        self, env: Any, iterations: int, seed: int, callback: Callback | None = None
    ) -> list[IterationRecord]:
        """Train for ``iterations`` iterations; return the per-iteration history."""
        seed = check_seed(seed)
        iterations = check_positive_int("iterations", iterations)
        env = make_vector_env(env, self.num_envs)
        self._check_env(env)
        self.observation_shape = tuple(env.single_observation_space.shape)
        env_seed, action_seed, *own_seeds, act_seed = split_seed(seed, 3 + self.random_streams)
        action_rng = np.random.default_rng(action_seed)
        self._evaluation_rng = np.random.default_rng(act_seed)
        self._start(env, [np.random.default_rng(s) for s in own_seeds])
        reset_seed: int | None = seed_int(env_seed)
        history: list[IterationRecord] = []
        env_steps = 0
        started = time.perf_counter()
        for iteration in range(1, iterations + 1):
            sampled, times = self._iteration(env, action_rng, reset_seed)
            reset_seed = None
            self.last_sample = sampled
            env_steps += sum(t.length for t in sampled)
            record = iteration_record(
                iteration, sampled, env_steps, time.perf_counter() - started, *times
            )
            history.append(record)
            if callback is not None:
                callback(record, self)
        return history

    def _check_env(self, env: Any) -> None:
        """Raise the one-line error if ``env``'s spaces or the settings do not fit it,
        before ``learn`` builds or samples anything (:mod:`agents.spaces`). Every learner
        reads its observations as a ``Box``; a subclass extends this with its own spaces."""
        check_box_observations(env.single_observation_space, self.name)

    @abstractmethod
    def _start(self, env: Any, rngs: list[np.random.Generator]) -> None:
        """Set up the model for ``env``."""

    @abstractmethod
    def _iteration(
        self, env: Any, rng: np.random.Generator, reset_seed: int | None
    ) -> tuple[list[Trajectory], tuple[float, float, float]]:
        """One iteration: its m trajectories and (sampling, label, fit) seconds.

        ``rng`` is the training action stream; ``reset_seed`` seeds the env's first reset
        of the run (None afterwards).
        """

    # ----- the policy --------------------------------------------------------------

    @abstractmethod
    def _preference_model(self) -> Preferences:
        """What the family reads, the learned function of the state (the learner must be
        trained): Ψ, a table, a linear mean, Q (:mod:`agents.policy`)."""

    def _action_set(self) -> np.ndarray | None:
        """The action vectors the family's choices stand for (None: the choices are the
        actions)."""
        return None

    def _preferences(self, states: np.ndarray) -> np.ndarray:
        """The family's input on a batch of states (the learner must be trained)."""
        return self._preference_model().values(states)

    @property
    def policy(self) -> Policy:
        """The learner's policy on its own (:mod:`agents.policy`): its family over its
        current model, which acts, saves and loads without the learner. A view, not a
        copy (learning on changes it); ``act`` without a generator draws from the
        learner's evaluation stream (module docstring)."""
        shape = self._trained(self.observation_shape)
        if getattr(self, "_evaluation_rng", None) is None:
            self._evaluation_rng = np.random.default_rng(0)
        return Policy(
            self.name, shape, self.family, self._preference_model(), self._action_set(),
            rng=self._evaluation_rng,
        )

    def behaviour_probabilities(self, observations: np.ndarray) -> np.ndarray:
        """β(·|s), the policy as sampled (exploration included), ``(n, n_actions)``
        (:meth:`agents.policy.Policy.behaviour_probabilities`)."""
        return self.policy.behaviour_probabilities(observations)

    def act(
        self,
        observations: np.ndarray,
        deterministic: bool = False,
        rng: np.random.Generator | None = None,
    ) -> np.ndarray:
        """Actions for a batch: drawn from β with ``rng``, or, ``deterministic``, the
        policy's mode with its ties broken uniformly at random by one uniform per row from
        ``rng`` (``protocol.md``; :meth:`agents.policy.Policy.act`).

        Without ``rng`` the draws come from the run's evaluation stream after ``learn``
        (never a training stream: see the module docstring), and from a generator seeded
        with 0 after ``load``, so they are reproducible.
        """
        return self.policy.act(observations, deterministic, rng)

    def greedy(
        self, observations: np.ndarray, tie_uniforms: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(the deterministic actions of a batch, which rows were ties): the family's mode,
        row i's tie broken by its uniform ``tie_uniforms[i]`` in [0, 1)
        (:meth:`agents.policy.Policy.greedy`)."""
        return self.policy.greedy(observations, tie_uniforms)

    # ----- persistence -------------------------------------------------------------

    @abstractmethod
    def _state(self) -> dict[str, Any]:
        """The learned state, JSON-serialisable, for :meth:`save`."""

    @abstractmethod
    def _restore(self, state: Fields) -> None:
        """Inverse of :meth:`_state`, on a learner built from the file's ``params`` and
        ``observation_shape``: every field of ``state`` read through its checks
        (:class:`~agents.learner_file.Fields`), consistent with those two."""

    def save(self, path: str | os.PathLike) -> None:
        write_json_atomically(
            path,
            {
                "format_version": FORMAT_VERSION,
                "learner": self.name,
                "params": self.get_params(),
                "observation_shape": list(self._trained(self.observation_shape)),
                "state": self._state(),
            },
        )

    @classmethod
    def load(cls, path: str | os.PathLike) -> Learner:
        """The learner saved in ``path``, every field of the file checked first
        (:mod:`agents.learner_file`): a problem is one line naming the file and the field."""
        return cls.from_document(path, read_learner_document(path))

    @classmethod
    def from_document(cls, path: str | os.PathLike, document: dict[str, Any]) -> Learner:
        """The learner of a learner file's document (its own fields already checked,
        :func:`agents.learner_file.check_learner_document`), read from ``path``."""
        if document["learner"] != cls.name:
            raise ValueError(
                f"invalid learner file {str(path)!r}: holds {document['learner']!r}, "
                f"not {cls.name!r} (use agents.load to dispatch on the name)"
            )
        learner = cls._from_params(path, document["params"])
        learner.observation_shape = tuple(document["observation_shape"])
        learner._restore(Fields(path, "state", document["state"]))
        return learner

    @classmethod
    def _from_params(cls, path: str | os.PathLike, params: dict[str, Any]) -> Learner:
        """The learner of a file's ``params``: every hyperparameter (what
        :meth:`get_params` saved) and no other, checked by the constructor."""
        names = [
            name for name in inspect.signature(cls.__init__).parameters
            if name != "self" and name not in cls.data_arguments
        ]
        for name in params:
            if name not in names:
                raise file_error(
                    path, f"params.{name} {shown(params[name])}: not a hyperparameter of "
                    f"{cls.name}"
                )
        for name in names:
            if name not in params:
                raise file_error(
                    path, f"params.{name} is missing: expected every hyperparameter of "
                    f"{cls.name}"
                )
        try:
            return cls(**params)
        except (TypeError, ValueError) as error:
            raise file_error(path, f"params: {error}") from None


class BatchLearner(Learner):
    """A learner whose iteration samples m trajectories in lockstep, then updates once.

    Subclasses implement ``_update(sampled)``, which returns the seconds it spent on
    labels and on fitting (Algorithm 1 lines 5-8 for PolicyBoost).
    """

    def _sampling_family(self) -> PolicyFamily:
        """The family Algorithm 1 line 4 samples with this iteration: the policy's own."""
        return self.family

    @abstractmethod
    def _update(self, sampled: list[Trajectory]) -> tuple[float, float]:
        """Learn from this iteration's trajectories; return (label seconds, fit seconds)."""

    def _iteration(
        self, env: Any, rng: np.random.Generator, reset_seed: int | None
    ) -> tuple[list[Trajectory], tuple[float, float, float]]:
        clock = time.perf_counter()
        sampled = sample_trajectories(
            env, self._sampling_family(), self._preferences, self.n_trajectories, rng,
            seed=reset_seed,
        )
        time_sampling = time.perf_counter() - clock
        time_labels, time_fit = self._update(sampled)
        return sampled, (time_sampling, time_labels, time_fit)


def sample_trajectories(
    env: Any,
    family: PolicyFamily,
    preferences: Callable[[np.ndarray], np.ndarray],
    m: int,
    rng: np.random.Generator,
    seed: int | None = None,
) -> list[Trajectory]:
    """Algorithm 1 line 4: m trajectories of the family's behaviour policy, drawn with
    ``rng``; each step stores the family's probability and the preferences."""

    def decide(states: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, ...]:
        values = preferences(states)
        actions, probabilities = family.sample(values, rng)
        return actions, probabilities, values

    return run_episodes(env, decide, m, seed=seed)
