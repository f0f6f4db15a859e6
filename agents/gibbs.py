"""A Gibbs policy over a tree potential: the policy half that PolicyBoost and NPPG share.

    π(a|s) = exp Ψ(s, a) / Σ_b exp Ψ(s, b)          (paper, section 2.3)
    β(a|s) = (1 - ε)·π(a|s) + ε/|A|                 (ε-greedy exploration)

The family (:class:`agents.policies.GibbsFamily`) samples the trajectories from β
(Algorithm 1 line 4); ``act(deterministic=True)`` takes argmax_a Ψ(s, a). Ψ is a
:class:`~agents.potential.TreePotential`, saved as its merged LightGBM model, so a
loaded learner gives bit-identical probabilities.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from agents.base import BatchLearner
from agents.policies import GibbsFamily
from agents.potential import TreePotential


class GibbsTreeLearner(BatchLearner):
    """A batch learner whose policy is Gibbs over a LightGBM tree potential.

    Subclasses set ``initial_potential`` (Ψ0) and have the attributes ``epsilon``,
    ``tree_depth``, ``min_leaf_fraction``, ``prune_fraction`` and ``num_threads``, and ``family``, a
    :class:`~agents.policies.GibbsFamily` of their ε; they implement ``_update`` and may
    extend ``_start``.
    """

    initial_potential: ClassVar[float]
    epsilon: float
    tree_depth: int
    min_leaf_fraction: float
    prune_fraction: float
    num_threads: int
    family: GibbsFamily
    potential: TreePotential | None = None

    def _new_potential(self, n_actions: int) -> TreePotential:
        return TreePotential(
            n_actions,
            initial_value=self.initial_potential,
            max_depth=self.tree_depth,
            min_leaf_fraction=self.min_leaf_fraction,
            num_threads=self.num_threads,
            prune_fraction=self.prune_fraction,
        )

    def _start(self, env: Any, rngs: list[np.random.Generator]) -> None:
        if not isinstance(env.single_action_space, spaces.Discrete):
            raise ValueError(
                f"invalid env action space {env.single_action_space}: a Gibbs policy needs "
                "a Discrete action space"
            )
        self.potential = self._new_potential(int(env.single_action_space.n))

    def _preferences(self, states: np.ndarray) -> np.ndarray:
        return self._trained(self.potential).values(states)

    def _state(self) -> dict[str, Any]:
        potential = self._trained(self.potential)
        return {"n_actions": potential.n_actions, "model": potential.model_string()}

    def _restore(self, state: dict[str, Any]) -> None:
        self.potential = self._new_potential(int(state["n_actions"]))
        self.potential.load_model_string(state["model"])
