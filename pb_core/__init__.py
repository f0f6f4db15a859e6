"""The foundation every package of PolicyBoost Bench may import (numpy and the stdlib only).

- :mod:`pb_core.checks`: the one-line argument checks (seeds, ints, numbers, choices).
- :mod:`pb_core.schema`: the checked reading of a document's typed fields, which every
  file format's reader uses with its own error and wording.
- :mod:`pb_core.files`: atomic file writing (a temporary name, then a rename), and the
  check of an output path before the work that will write it.
- :mod:`pb_core.seeds`: how a run's seed splits into its random streams.
- :mod:`pb_core.scoring`: how an env's episodes are scored, which every env declares.
- :mod:`pb_core.trajectory`: :class:`~pb_core.trajectory.Trajectory`, one recorded
  episode: what the learners learn from and what a demonstration file holds.

Layering: ``pb_core`` imports no other package of the project; ``pb_envs``, ``agents``,
``demos`` and ``pb_bench`` may all import it.
"""
