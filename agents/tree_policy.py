"""The policy half that PolicyBoost and NPPG share: a policy family over a tree potential.

Discrete actions (paper, section 2.3): a Gibbs policy over Ψ(s, ·), a
:class:`~agents.trees.potential.TreePotential` (one model over the state and the action),
with ε-greedy exploration,

    π(a|s) = exp Ψ(s, a) / Σ_b exp Ψ(s, b),          β(a|s) = (1 - ε)·π(a|s) + ε/|A|.

Continuous actions (a one-dimensional ``Box``, the helicopter's four controls): a
Gaussian of width σ around Ψ(s) in R^k, a :class:`~agents.trees.potential.VectorTreePotential`
(one forest per action dimension: the paper's "four policy functions simultaneously,
each for an input", section 4.3), with ε-greedy exploration uniform in the box,

    π(a|s) = Π_k N(a_k; Ψ_k(s), σ²),                 β(a|s) = (1 - ε)·π(a|s) + ε/V.

The learner picks the family from the env's action space when ``learn`` starts
(:class:`~agents.policies.GibbsFamily` or :class:`~agents.policies.GaussianFamily`).

Sampling (Algorithm 1 line 4), ``sampling``: ``"gibbs"`` draws from β; ``"greedy"`` is
the authors' sampler. Over discrete actions it takes argmax Ψ (ties uniform, so
uniformly random while Ψ is constant) and stores π of the action taken
(:class:`~agents.policies.GibbsFamily`). Over continuous actions the authors' code drew
the Gaussian a_k = Ψ_k(s) + σ·N(0, 1) once Ψ had a tree and a uniform action in the box
before that, while Ψ was constant: ``"greedy"`` does the same (the uniform draws are
those of the Gaussian family with ε = 1), and ``"gibbs"`` draws the Gaussian from the
first iteration. ``act(deterministic=True)`` takes argmax_a Ψ(s, a), or Ψ(s) clipped
to the box. Ψ is saved as its merged LightGBM model(s), so a loaded learner gives
bit-identical probabilities.

Action features (discrete actions), ``action_features``: ``None`` (the rows are the
state and the action), ``"env"`` (the blocks the env names in its
``metadata["action_features"]``, as Ms. Pac-Man's ``obs_type="features"`` does; an env
that names none is refused when ``learn`` starts) or an explicit list of one list of
column indices per action (:mod:`agents.trees.potential`). The resolved columns are saved
with the model.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from agents.base import BatchLearner
from agents.learner_file import Fields, read_box, shown
from agents.policies import (
    SAMPLINGS,
    GaussianFamily,
    GibbsFamily,
    PolicyFamily,
    is_bounded_vector_box,
)
from agents.spaces import is_discrete_from_zero
from agents.trees.potential import TreePotential, VectorTreePotential, action_feature_columns
from agents.trees.saved import read_action_columns, read_discrete_potential, read_vector_potential
from pb_core.checks import check_choice, check_number, check_positive_int


class TreePolicyLearner(BatchLearner):
    """A batch learner whose policy is a family over a LightGBM tree potential.

    Subclasses set ``initial_potential`` (Ψ0 of the discrete potential; the continuous
    one starts from Ψ0 = 0, the Gaussian centred in the middle of a symmetric box) and
    set the hyperparameters they share, ``epsilon``, ``sampling``, ``width``,
    ``tree_depth``, ``min_leaf_fraction``, ``prune_fraction``, ``action_features`` and
    ``num_threads``, through :meth:`_set_tree_hyperparameters`, which checks them once
    for both; they implement ``_update`` (fitting through :meth:`_fit_tree`) and may
    extend ``_start``.
    """

    initial_potential: ClassVar[float]
    epsilon: float
    sampling: str
    width: float
    tree_depth: int
    min_leaf_fraction: float | str
    prune_fraction: float
    num_threads: int
    family: PolicyFamily
    potential: TreePotential | VectorTreePotential | None = None

    @property
    def continuous(self) -> bool:
        """Whether the policy is over a continuous (``Box``) action space."""
        return isinstance(self.potential, VectorTreePotential)

    auto_min_leaf_fractions: ClassVar[dict[str, float] | None] = None
    """A learner that takes ``min_leaf_fraction="auto"``: the fraction by policy family."""

    def _set_tree_hyperparameters(
        self,
        epsilon: float,
        sampling: str,
        width: float,
        tree_depth: int,
        min_leaf_fraction: float | str,
        prune_fraction: float,
        action_features: str | list[list[int]] | None,
        num_threads: int,
    ) -> None:
        """Check and set the hyperparameters PolicyBoost and NPPG share, and the Gibbs
        family the policy starts with (:meth:`_start` puts the Gaussian one in its place
        on a continuous action space); a bad value is the one-line error of
        :mod:`pb_core.checks`.

        ``min_leaf_fraction`` is a number in (0, 1], or ``"auto"`` only for a learner
        with ``auto_min_leaf_fractions`` (PolicyBoost: the fraction by policy family,
        resolved in :meth:`_tree_settings`); NPPG has none, so its ``"auto"`` is refused
        as any other value that is not a number.
        """
        self.epsilon = check_number("epsilon", epsilon, 0.0, 1.0)
        self.width = check_number("width", width, 0.0, open_low=True)
        self.tree_depth = check_positive_int("tree_depth", tree_depth)
        if isinstance(min_leaf_fraction, str) and self.auto_min_leaf_fractions is not None:
            self.min_leaf_fraction = check_choice(
                "min_leaf_fraction", min_leaf_fraction, ("auto",), " or a number > 0 and <= 1"
            )
        else:
            self.min_leaf_fraction = check_number(
                "min_leaf_fraction", min_leaf_fraction, 0.0, 1.0, open_low=True
            )
        self.prune_fraction = check_number("prune_fraction", prune_fraction, 0.0, 0.9)
        self.num_threads = check_positive_int("num_threads", num_threads)
        self.action_features = check_action_features(action_features)
        self.sampling = check_choice("sampling", sampling, SAMPLINGS)
        self.family = GibbsFamily(self.epsilon, self.sampling)
        self.potential = None

    def _tree_settings(self, family: str) -> dict[str, Any]:
        """The trees' settings under the policy ``family`` (``"gibbs"``, ``"gaussian"``)."""
        min_leaf_fraction = self.min_leaf_fraction
        if min_leaf_fraction == "auto" and self.auto_min_leaf_fractions is not None:
            min_leaf_fraction = self.auto_min_leaf_fractions[family]
        return {
            "max_depth": self.tree_depth,
            "min_leaf_fraction": min_leaf_fraction,
            "num_threads": self.num_threads,
            "prune_fraction": self.prune_fraction,
        }

    def _discrete_policy(self, n_actions: int, action_columns: np.ndarray | None = None) -> None:
        self.potential = TreePotential(
            n_actions,
            initial_value=self.initial_potential,
            action_columns=action_columns,
            **self._tree_settings("gibbs"),
        )
        self.family = GibbsFamily(self.epsilon, self.sampling)

    def _action_columns(self, env: Any, n_actions: int) -> np.ndarray | None:
        """The blocks of ``action_features`` for ``env`` (module docstring)."""
        action_features = self.action_features
        if action_features is None:
            return None
        if action_features == "env":
            action_features = env.metadata.get("action_features")
            if action_features is None:
                raise ValueError(
                    "invalid action_features 'env': the env names no action features in "
                    "its metadata['action_features']; expected None or a list of columns"
                )
        width = int(np.prod(env.single_observation_space.shape))
        return action_feature_columns(action_features, n_actions, width)

    def _continuous_policy(self, low: np.ndarray, high: np.ndarray) -> None:
        self.potential = VectorTreePotential(
            len(low), initial_value=0.0, **self._tree_settings("gaussian")
        )
        self.family = GaussianFamily(self.width, low, high, self.epsilon)

    def _check_env(self, env: Any) -> None:
        """A Box of observations (any shape: the trees read it flattened), and actions
        ``Discrete(n)`` from 0 (with ``action_features`` that fit it) or a bounded
        one-dimensional Box."""
        super()._check_env(env)
        space = env.single_action_space
        if is_discrete_from_zero(space):
            self._action_columns(env, int(space.n))
        elif not is_bounded_vector_box(space):
            raise ValueError(
                f"invalid env action space {space} for {self.name}: expected Discrete(n) from 0 "
                "or a bounded one-dimensional Box"
            )

    def _start(self, env: Any, rngs: list[np.random.Generator]) -> None:
        space = env.single_action_space
        if isinstance(space, spaces.Discrete):
            self._discrete_policy(int(space.n), self._action_columns(env, int(space.n)))
        else:
            self._continuous_policy(space.low.astype(np.float64), space.high.astype(np.float64))

    def _sampling_family(self) -> PolicyFamily:
        """The family line 4 samples with: uniform in the box before the first tree under
        the authors' continuous sampler (module docstring), else the policy's."""
        if self.continuous and self.sampling == "greedy" and self.potential.n_trees == 0:
            return GaussianFamily(self.width, self.family.low, self.family.high, epsilon=1.0)
        return self.family

    def _fit_tree(
        self,
        states: np.ndarray,
        actions: np.ndarray,
        labels: np.ndarray,
        step_size: float,
        seed: int,
    ) -> None:
        """Fit h_t to the labels, one per example (discrete) or per example and action
        dimension (continuous), and add η_t·h_t to Ψ."""
        if self.continuous:
            self.potential.fit_tree(states, labels, step_size=step_size, seed=seed)
        else:
            self.potential.fit_tree(states, actions, labels, step_size=step_size, seed=seed)

    def _preference_model(self) -> TreePotential | VectorTreePotential:
        return self._trained(self.potential)

    def _state(self) -> dict[str, Any]:
        potential = self._trained(self.potential)
        if self.continuous:
            return {
                "action_low": self.family.low.tolist(),
                "action_high": self.family.high.tolist(),
                **potential.state(),
            }
        return potential.state()

    def _restore(self, state: Fields) -> None:
        """The saved potential (:meth:`_state`; :mod:`agents.trees.saved`), its every field
        checked: the box and one model per action dimension over the observation
        (continuous actions), or the number of actions, the action feature columns (those
        of ``params.action_features``) and the one model over the observation, those
        columns and the action (discrete)."""
        shape = list(self.observation_shape)
        if "models" in state or "action_low" in state:
            state.only(("action_low", "action_high", "models"))
            low, high = read_box(state)
            self.potential = read_vector_potential(
                state, shape, len(low), f"{state.name}.action_low", 0.0,
                **self._tree_settings("gaussian"),
            )
            self.family = GaussianFamily(self.width, low, high, self.epsilon)
            return
        state.only(("n_actions", "action_columns", "model"))
        n_actions = state.integer("n_actions", 1)
        columns = self._saved_columns(state, n_actions, int(np.prod(shape)))
        self.potential = read_discrete_potential(
            state, shape, n_actions, columns, self.initial_potential,
            **self._tree_settings("gibbs"),
        )
        self.family = GibbsFamily(self.epsilon, self.sampling)

    def _saved_columns(self, state: Fields, n_actions: int, width: int) -> np.ndarray | None:
        """A learner file's ``action_columns``: None as ``params.action_features`` is None,
        else one row of column indices (-1: none) per action, within the observation's
        width (and the columns ``params.action_features`` lists, if it lists them). A file
        written before action features existed has no ``action_columns``: None."""
        saved = state.get("action_columns") if "action_columns" in state else None
        if saved is None or self.action_features is None:
            if saved is not None or self.action_features is not None:
                raise state.fail(
                    "action_columns", f"{shown(saved)}: expected "
                    + ("None, as params.action_features is None" if saved is not None else
                       f"the columns of params.action_features {shown(self.action_features)}")
                )
            return None
        columns = read_action_columns(state, n_actions, width)
        if isinstance(self.action_features, list) and not np.array_equal(
            columns, action_feature_columns(self.action_features, n_actions, width)
        ):
            raise state.fail(
                "action_columns", f"{shown(saved)}: expected the columns of "
                f"params.action_features {shown(self.action_features)}"
            )
        return columns


def check_action_features(value: Any) -> str | list[list[int]] | None:
    """``action_features`` as given, if it is None, ``"env"`` or a list of lists of ints
    (the count and range are checked against the env when ``learn`` starts)."""
    if value is None or value == "env":
        return value
    if isinstance(value, (list, tuple)) and all(
        isinstance(block, (list, tuple))
        and all(isinstance(c, (int, np.integer)) and not isinstance(c, bool) for c in block)
        for block in value
    ):
        return [[int(c) for c in block] for block in value]
    raise ValueError(
        f"invalid action_features {value!r}: expected None, 'env' or a list of one list "
        "of column indices per action"
    )
