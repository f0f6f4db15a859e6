"""Whether n episodes fit in memory: a huge ``--trajectories`` or ``--episodes`` is one
line saying what would fit, not a MemoryError traceback.

:func:`agents.episodes.run_episodes` keeps every step of every episode it runs (the
learners' m sampled trajectories, an evaluation's or a rollout's n episodes), and the
vector env holds a row per episode run at once. A step keeps the observation, the
action, the policy's preferences (one per action, or the Gaussian's mean), the
probability, the reward and the episode's index, 8 bytes each, twice over while the
episodes are regrouped from the time steps (:func:`~agents.episodes.run_episodes`'s
records, then their concatenation). An episode is counted at the env's horizon, the
length a good Helicopter policy or a Corridor World random walk does reach. A count is
refused when its episodes need more than the memory available now (Linux's
``MemAvailable``, capped by the cgroup's ``memory.max``; elsewhere the free physical
pages). What the learners keep besides (labels, pools, LightGBM's datasets) comes on
top, so an accepted count may still be too large for a learner; a refused one could
never run.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import gymnasium as gym
from gymnasium import spaces

BYTES_PER_NUMBER = 8
COPIES = 2
"""The steps' records and their regrouped concatenation exist together for a moment."""


def _meminfo_available() -> int | None:
    try:
        text = Path("/proc/meminfo").read_text()
    except OSError:
        return None
    for line in text.splitlines():
        if line.startswith("MemAvailable:"):
            return int(line.split()[1]) * 1024
    return None


def _cgroup_room() -> int | None:
    """What the cgroup (v2) of a container lets this process still allocate, if it is capped."""
    try:
        limit = Path("/sys/fs/cgroup/memory.max").read_text().strip()
        used = Path("/sys/fs/cgroup/memory.current").read_text().strip()
    except OSError:
        return None
    if not (limit.isdigit() and used.isdigit()):
        return None  # "max": not capped
    return max(int(limit) - int(used), 0)


def available_memory() -> int:
    """The bytes of memory available now (module docstring)."""
    available = _meminfo_available()
    if available is None:
        pages = "SC_AVPHYS_PAGES" if "SC_AVPHYS_PAGES" in os.sysconf_names else "SC_PHYS_PAGES"
        available = os.sysconf(pages) * os.sysconf("SC_PAGE_SIZE")
    room = _cgroup_room()
    return available if room is None else min(available, room)


def _numbers(space: spaces.Space) -> int:
    return math.prod(space.shape) if space.shape else 1


def episode_bytes(horizon: int, observation_space: spaces.Space, action_space: spaces.Space
                  ) -> int:
    """The bytes that one episode of ``horizon`` steps takes while it is run (module docstring)."""
    preferences = action_space.n if isinstance(action_space, spaces.Discrete) else _numbers(
        action_space)
    per_step = _numbers(observation_space) + _numbers(action_space) + preferences + 3
    return COPIES * BYTES_PER_NUMBER * per_step * horizon


def _size(count: float) -> str:
    for unit, scale in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20)):
        if count >= scale:
            return f"{count / scale:.1f} {unit}"
    return f"{count / 2**10:.1f} KiB"


def check_episodes_fit(name: str, count: int, env_id: str, env_kwargs: dict[str, Any]) -> int:
    """``count`` (the option ``name``'s value) if that many episodes of ``env_id`` fit in
    the memory available (module docstring), else a one-line ValueError with how many do."""
    env = gym.make(env_id, **env_kwargs)
    try:
        horizon = int(env.spec.max_episode_steps)
        need = episode_bytes(horizon, env.observation_space, env.action_space)
    finally:
        env.close()
    available = available_memory()
    if count * need > available:
        raise ValueError(
            f"invalid {name} {count}: {count} episodes of {env_id} (up to {horizon} steps each) "
            f"need up to {_size(count * need)}, {_size(available)} of memory is available: "
            f"expected at most {available // need:,}"
        )
    return count
