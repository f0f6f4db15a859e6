"""PolicyBoost's two trajectory pools (Algorithm 1 lines 1 and 8, section 3.4)."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Generic, TypeVar

import numpy as np

Item = TypeVar("Item")


class BestPool(Generic[Item]):
    """The ``capacity`` highest-scoring items seen so far (Pool_best).

    An item leaves only when beaten: among equal scores the one already in the pool
    stays, so demonstrations put in at the start (section 3.5) are replaced only by
    strictly better trajectories.
    """

    def __init__(self, capacity: int, score: Callable[[Item], float]):
        self.capacity = int(capacity)
        self.score = score
        self.items: list[Item] = []

    def update(self, candidates: Iterable[Item]) -> None:
        merged = self.items + list(candidates)
        # sorted() is stable: incumbents, listed first, win ties.
        self.items = sorted(merged, key=lambda item: -self.score(item))[: self.capacity]


class ReservoirPool(Generic[Item]):
    """A uniform sample of ``capacity`` items of everything offered (Pool_uniform).

    Reservoir sampling (Vitter's algorithm R): after n offers, every offered item is
    in the pool with probability capacity / n.
    """

    def __init__(self, capacity: int, rng: np.random.Generator):
        self.capacity = int(capacity)
        self.rng = rng
        self.items: list[Item] = []
        self.seen = 0

    def update(self, candidates: Iterable[Item]) -> None:
        for item in candidates:
            self.seen += 1
            if len(self.items) < self.capacity:
                self.items.append(item)
            else:
                slot = int(self.rng.integers(0, self.seen))
                if slot < self.capacity:
                    self.items[slot] = item
