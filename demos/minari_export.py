"""Export of a demonstration file to a Minari dataset, for the rest of the offline-RL
ecosystem (``pip install "policyboost-bench[minari]"``).

:func:`to_minari` checks the file as :func:`demos.load` does (a file that does not
replay exactly is refused), replays every episode on the recorded env, in the recorded
decision mode and the observation mode asked for, and creates the dataset
``dataset_id`` from the episodes (``minari.create_dataset_from_buffers``, which needs
no jax, unlike Minari's ``DataCollector``) in Minari's dataset folder
(``MINARI_DATASETS_PATH``, by default ``~/.minari/datasets``). Minari stores the final
observation of each episode too, and the env's spec, so
``dataset.recover_environment()`` works where ``pb_envs`` is installed. Observations are
stored as they are (no JPEG encoding of the grid planes). All the file's episodes must
share one env id and keywords.

minari is imported on call: without it, :func:`to_minari` says how to install it.
"""

from __future__ import annotations

import os
from typing import Any

import gymnasium as gym
import numpy as np

from demos.format import Episode, read
from demos.replay import load, replay_env_kwargs


def to_minari(
    path: str | os.PathLike,
    dataset_id: str,
    obs_type: str | None = None,
    author: str | None = None,
    description: str | None = None,
) -> Any:
    """Create the Minari dataset ``dataset_id`` (e.g. ``"policyboost/pacman-demos-v0"``)
    from the file ``path``; returns the ``minari.MinariDataset``."""
    try:
        import minari
    except ImportError:
        raise ImportError(
            "demos.to_minari needs minari: pip install 'policyboost-bench[minari]'"
        ) from None
    load(path, obs_type=obs_type)  # refuses a file that does not replay exactly
    episodes = read(path)
    settings = {(e.env_id, repr(sorted(e.env_kwargs.items()))) for e in episodes}
    if len(settings) != 1:
        raise ValueError(
            f"invalid demo file '{path}' for Minari: its episodes use {len(settings)} env "
            "settings; a dataset has one env"
        )
    kwargs, _ = replay_env_kwargs(episodes[0], obs_type, None)
    env = gym.make(episodes[0].env_id, disable_env_checker=True, **kwargs)
    try:
        buffers = [_buffer(env, index, episode) for index, episode in enumerate(episodes)]
        sources = sorted({e.source for e in episodes})
        return minari.create_dataset_from_buffers(
            dataset_id=dataset_id,
            buffer=buffers,
            env=env,
            algorithm_name="; ".join(sources),
            author=author,
            description=description
            or f"{len(episodes)} demonstrations from {os.fspath(path)} (source: "
            f"{'; '.join(sources)}), exported by policyboost-bench's demos",
            jpeg_encoding=False,
        )
    finally:
        env.close()


def _buffer(env: gym.Env, index: int, episode: Episode) -> Any:
    """One episode as Minari's ``EpisodeBuffer``: every observation, the last one too."""
    from minari.data_collector import EpisodeBuffer

    observation, _ = env.reset(seed=episode.seed)
    observations, terminations, truncations = [observation], [], []
    for action in episode.actions.tolist():
        observation, _, terminated, truncated, _ = env.step(action)
        observations.append(observation)
        terminations.append(bool(terminated))
        truncations.append(bool(truncated))
    return EpisodeBuffer(
        id=index,
        seed=episode.seed,
        observations=np.stack(observations),
        actions=episode.actions.copy(),
        rewards=episode.rewards.tolist(),
        terminations=terminations,
        truncations=truncations,
    )
