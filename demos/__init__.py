"""Demonstrations: a pygame recorder of human play, and the replay-verified file format.

- :mod:`demos.format`: the file format (version 1, ``.npz`` arrays plus a JSON metadata
  record) and :func:`save` / :func:`read`;
- :mod:`demos.replay`: :func:`load`, which reads, replays and verifies a file and
  returns :class:`pb_core.trajectory.Trajectory` objects (in any observation and
  decision mode), and :func:`replay` for one episode; :mod:`demos.junction` cuts a
  tick-by-tick recording into junction steps;
- :mod:`demos.record`: the recorder, ``python -m demos.record ENV_ID --out FILE``
  (also ``pb-bench record``), with :mod:`demos.controls`, its keys per env;
- :mod:`demos.scripted`: an episode played by a program, ready to save;
  :data:`SHIPPED_DEMOS`: the 10 shipped Ms. Pac-Man demonstrations, which
  :mod:`demos.shipped` makes that way (``python -m demos.shipped``);
- :mod:`demos.minari_export`: :func:`to_minari`, if ``minari`` is installed (the
  ``minari`` extra).

``demos`` depends on ``pb_envs`` and ``pb_core`` only; pygame and minari are imported
when used.
"""

from pathlib import Path

from demos.format import FORMAT_VERSION, DemoFileError, Episode, read, save
from demos.minari_export import to_minari
from demos.replay import load, replay

SHIPPED_DEMOS = Path(__file__).with_name("data") / "pacman_starter_imperfect.npz"
"""The 10 shipped Ms. Pac-Man demonstrations (scripted, see :mod:`demos.shipped`)."""

__all__ = [
    "FORMAT_VERSION",
    "SHIPPED_DEMOS",
    "DemoFileError",
    "Episode",
    "load",
    "read",
    "replay",
    "save",
    "to_minari",
]
