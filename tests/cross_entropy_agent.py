"""A learner from outside the package, for the test that puts a user's agent on the
leaderboard (``tests/test_user_agent.py``): the cross-entropy method over linear
softmax policies.

Each iteration draws ``n_trajectories`` weight matrices from a Gaussian, plays one
episode with each (the greedy action of ``W @ [observation, 1]``, rows of the vector env
in lockstep), and refits the Gaussian's mean and spread to the ``elite`` best episodes.
The policy is the mean's greedy action, ties broken by ``rng`` (``protocol.md``).
"""

from __future__ import annotations

import json

import numpy as np

from agents.base import iteration_record
from agents.episodes import run_episodes
from pb_core.files import write_json_atomically


class CrossEntropyLearner:
    """The cross-entropy method over linear greedy policies (module docstring)."""

    def __init__(self, n_trajectories: int = 20, elite: float = 0.25, initial_std: float = 1.0,
                 noise: float = 0.05):
        self.n_trajectories = n_trajectories
        self.elite = elite
        self.initial_std = initial_std
        self.noise = noise
        self.mean: np.ndarray | None = None
        self.last_sample = None

    def get_params(self) -> dict:
        return {"n_trajectories": self.n_trajectories, "elite": self.elite,
                "initial_std": self.initial_std, "noise": self.noise}

    @property
    def num_envs(self) -> int:
        return self.n_trajectories

    @staticmethod
    def _features(observations: np.ndarray) -> np.ndarray:
        observations = np.asarray(observations, dtype=np.float64).reshape(len(observations), -1)
        return np.hstack([observations, np.ones((len(observations), 1))])

    def learn(self, env, iterations: int, seed: int, callback=None) -> list:
        rng = np.random.default_rng(seed)
        actions = int(env.single_action_space.n)
        features = int(np.prod(env.single_observation_space.shape)) + 1
        self.mean = np.zeros((actions, features))
        std = np.full_like(self.mean, self.initial_std)
        history, env_steps = [], 0
        reset_seed = seed
        for iteration in range(1, iterations + 1):
            weights = self.mean + std * rng.standard_normal((self.n_trajectories, *self.mean.shape))

            def decide(states, rows, weights=weights):
                preferences = np.einsum("raf,rf->ra", weights[rows], self._features(states))
                return preferences.argmax(axis=1), None, None

            sample = run_episodes(env, decide, self.n_trajectories, seed=reset_seed)
            reset_seed = None
            env_steps += sum(t.length for t in sample)
            scores = np.array([t.total_return for t in sample])
            best = np.argsort(-scores, kind="stable")[: max(2, int(self.elite * len(sample)))]
            self.mean = weights[best].mean(axis=0)
            std = weights[best].std(axis=0) + self.noise
            self.last_sample = sample
            record = iteration_record(iteration, sample, env_steps, 0.0)
            history.append(record)
            if callback is not None:
                callback(record, self)
        return history

    def act(self, observations, deterministic: bool = False, rng=None):
        preferences = self._features(observations) @ self.mean.T
        rng = np.random.default_rng() if rng is None else rng
        if not deterministic:
            preferences = preferences + rng.gumbel(size=preferences.shape)
        tied = preferences == preferences.max(axis=1, keepdims=True)
        # among the maximal actions, the one a uniform picks (protocol.md's tie rule)
        pick = (rng.random(len(tied)) * tied.sum(axis=1)).astype(np.int64)
        return np.argmax(np.cumsum(tied, axis=1) > pick[:, None], axis=1)

    def save(self, path) -> None:
        write_json_atomically(path, {"params": self.get_params(), "mean": self.mean.tolist()})

    @classmethod
    def load(cls, path) -> CrossEntropyLearner:
        with open(path, encoding="utf-8") as stream:
            document = json.load(stream)
        learner = cls(**document["params"])
        learner.mean = np.asarray(document["mean"])
        return learner
