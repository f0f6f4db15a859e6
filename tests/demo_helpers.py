"""Episodes and hand-edited files for the demos tests."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import pb_envs  # noqa: F401  (registers the ids)
from demos.format import Episode, digest
from demos.scripted import scripted_episode

CORRIDOR = "CorridorWorld-PB-v0"


def walk_left(observation, info, env):
    return 0, None


def corridor_episode(seed: int, source: str = "test: always left") -> Episode:
    """A short Corridor World episode (about 25 steps walking left)."""
    return scripted_episode(CORRIDOR, walk_left, seed, source)


def arrays_of(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as npz:
        return {name: npz[name] for name in npz.files}


def metadata_of(arrays: dict[str, np.ndarray]) -> dict:
    return json.loads(str(arrays["metadata"]))


def write_edited(path: Path, arrays: dict[str, np.ndarray], document: dict | None = None,
                 rehash: tuple[int, str] | None = None) -> Path:
    """Write ``arrays`` (and ``document`` as the metadata) to ``path`` as a demo file;
    ``rehash=(episode, array)`` updates that array's digest, as a careful forger would."""
    arrays = dict(arrays)
    if document is None:
        document = metadata_of(arrays)
    if rehash is not None:
        episode, name = rehash
        document["episodes"][episode]["sha256"][name] = digest(arrays[f"{name}_{episode}"])
    arrays["metadata"] = np.array(json.dumps(document))
    np.savez_compressed(path, **arrays)
    return path
