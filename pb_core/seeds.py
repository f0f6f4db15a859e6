"""How a run's seed splits into its random streams (``protocol.md``: every stream of a run
derives from its seed through ``numpy.random.SeedSequence(seed)``).

:func:`split_seed` is the one split: the ``n`` children of ``SeedSequence(seed)``, for
``numpy.random.default_rng``; :func:`seed_int` gives a child as an int seed (its first
32-bit word), for an env's ``reset(seed=...)`` or a controller. Child k of a split into n
is child k of a split into any larger n (``SeedSequence.spawn`` numbers its children), so
a stream keeps its numbers when a run gains streams after it.
"""

from __future__ import annotations

import numpy as np

from pb_core.checks import check_positive_int, check_seed


def split_seed(seed: int, n: int) -> list[np.random.SeedSequence]:
    """The ``n`` independent streams of ``seed`` (module docstring)."""
    return np.random.SeedSequence(check_seed(seed)).spawn(check_positive_int("n", n))


def seed_int(stream: np.random.SeedSequence) -> int:
    """A stream of :func:`split_seed` as an int seed."""
    return int(stream.generate_state(1)[0])
