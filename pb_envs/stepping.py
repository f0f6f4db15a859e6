"""When a single env of ``pb_envs`` may step: after a reset, until its episode ends.

Every single env refuses a step before its first ``reset`` and a step after its episode
ended, terminated or truncated by the env itself, with the one-line ``RuntimeError`` of
:func:`check_episode_running`, before anything changes (state, generator, rendering),
until the next ``reset``. The truncation at the registration's ``max_episode_steps`` is
Gymnasium's ``TimeLimit`` wrapper's, which the env under it does not see: a step after
it is refused only by an env that truncates itself there too (Ms. Pac-Man's level
clock). The native vector envs have their own rule for ended rows, their
``autoreset_mode`` (:mod:`pb_envs.autoreset`).
"""

from __future__ import annotations


def check_episode_running(started: bool, over: bool) -> None:
    """The one-line error for a step with no episode running: none ``started`` yet (no
    reset), or the last one ``over``."""
    if not started:
        raise RuntimeError("call reset() before step()")
    if over:
        raise RuntimeError("the episode is over: call reset() before step()")
