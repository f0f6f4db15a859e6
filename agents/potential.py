"""The potential function Ψ: an additive model of LightGBM regression trees.

Ψ(s, a) = Ψ0 + Σ_t η_t h_t(s, a)  (paper, section 2.3 and Algorithm 1 lines 2 and 7).

One model serves all actions, as in the paper: a tree's inputs are the raw state
features followed by the action as a categorical feature. Each h_t is one LightGBM
boosting round (the paper's "small, say 1, number of iterations", section 3.3) of
least-squares regression on the gradient labels, from zero (``boost_from_average``
off, so a leaf's value is the mean label of its examples) with ``learning_rate = η_t``,
so that the tree LightGBM stores is already η_t·h_t.

Evaluating Ψ never costs one LightGBM call per tree: after every fit the new tree's
text is appended to one merged LightGBM model (the model-file format allows any number
of trees), so Ψ on a batch of states for all actions is one ``Booster.predict`` call
over ``n_states × n_actions`` rows, summing all trees in LightGBM's C++ code.
``increment(states, since=k)`` sums only the trees after the first k, which lets a
caller holding Ψ from k trees ago bring it up to date cheaply.

Tree size. The paper's "tree depth" (100) is LightGBM's ``max_depth``. So that depth,
not LightGBM's leaf cap, limits a tree, ``num_leaves`` is set for every fit to
⌈n / min_leaf⌉, the most leaves a tree on n examples can have (capped at LightGBM's
maximum, 131072); setting it to the maximum outright gives the same trees but costs
seconds per fit in LightGBM's per-leaf allocations. The smallest leaf, min_leaf
(LightGBM's ``min_data_in_leaf``), is a fraction of the examples, ``min_leaf_fraction``
(default 0.005, so a tree has at most 200 leaves): the paper's WEKA trees stopped
splitting by a relative criterion too (a node's variance below a fraction of the
root's). A fixed leaf size does not fit both ends of a run: on Mountain Car the
training set shrinks from 140,000 examples (70 unfinished trajectories of 2,000 steps)
to under 10,000, and 20-example leaves then grow trees of thousands of leaves that make
sampling 30 times slower without learning faster (measured: 180 steps after 50
iterations in 660 s, against 150 after 45 in 56 s with the fraction). Features are
binned by LightGBM (255 bins per feature, its default), which bounds how finely one
tree can split a feature.
"""

from __future__ import annotations

import math

import lightgbm as lgb
import numpy as np

LIGHTGBM_MAX_LEAVES = 131072


class TreePotential:
    """Ψ over ``n_actions`` discrete actions, grown one tree at a time."""

    def __init__(
        self,
        n_actions: int,
        initial_value: float = 1.0,
        max_depth: int = 100,
        min_leaf_fraction: float = 0.005,
        num_threads: int = 1,
    ):
        self.n_actions = int(n_actions)
        self.initial_value = float(initial_value)
        self.max_depth = int(max_depth)
        self.min_leaf_fraction = float(min_leaf_fraction)
        self.num_threads = int(num_threads)
        self._header: str | None = None
        self._trees: list[str] = []
        self._booster: lgb.Booster | None = None

    @property
    def n_trees(self) -> int:
        return len(self._trees)

    def tree_params(self, labels: np.ndarray, step_size: float, seed: int) -> dict:
        """The LightGBM parameters of one fit (see the module docstring for the leaf count)."""
        n_examples = len(labels)
        min_leaf = max(1, math.ceil(self.min_leaf_fraction * n_examples))
        return {
            "objective": "regression",
            "boosting": "gbdt",
            "learning_rate": step_size,
            "boost_from_average": False,
            "max_depth": self.max_depth,
            "num_leaves": int(min(LIGHTGBM_MAX_LEAVES, max(2, math.ceil(n_examples / min_leaf)))),
            "min_data_in_leaf": min_leaf,
            "min_sum_hessian_in_leaf": 0.0,
            "lambda_l2": 0.0,
            "num_threads": self.num_threads,
            "deterministic": True,
            "force_row_wise": True,
            "seed": seed,
            "verbosity": -1,
        }

    def features(self, states: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """The model's input rows: the raw state features, then the action."""
        states = np.asarray(states, dtype=np.float64).reshape(len(actions), -1)
        return np.column_stack((states, np.asarray(actions, dtype=np.float64)))

    def fit_tree(
        self,
        states: np.ndarray,
        actions: np.ndarray,
        labels: np.ndarray,
        step_size: float,
        seed: int,
    ) -> lgb.Booster | None:
        """Fit h_t to the labels (Algorithm 1 line 6) and add η_t·h_t to Ψ (line 7).

        Returns the one-tree booster of η_t·h_t alone. When every label is zero (no
        trajectory's reward differs from the baseline, as before any trajectory has
        reached the goal) the least-squares fit is h_t ≡ 0: it changes neither Ψ nor
        the policy, so no tree is fitted or stored, and None is returned. Skipping it
        keeps those iterations' sampling free of tree evaluations.
        """
        inputs = self.features(states, actions)
        labels = np.asarray(labels, dtype=np.float64)
        if not labels.any():
            return None
        action_column = inputs.shape[1] - 1
        dataset = lgb.Dataset(
            inputs, labels, categorical_feature=[action_column], params={"verbosity": -1}
        )
        tree = lgb.train(self.tree_params(labels, step_size, seed), dataset, num_boost_round=1)
        self._append(tree.model_to_string())
        return tree

    def _append(self, model_text: str) -> None:
        start = model_text.index("Tree=0\n")
        end = model_text.index("end of trees")
        header = "".join(
            line + "\n"
            for line in model_text[:start].splitlines()
            if not line.startswith("tree_sizes=")
        )
        body = model_text[start + len("Tree=0\n") : end].rstrip("\n")
        if self._header is None:
            self._header = header
        self._trees.append(body)
        self._booster = lgb.Booster(model_str=self.model_string())

    def model_string(self) -> str:
        """All trees as one LightGBM model (empty string before the first tree)."""
        if not self._trees:
            return ""
        trees = "".join(f"Tree={k}\n{body}\n\n\n" for k, body in enumerate(self._trees))
        return f"{self._header}\n{trees}end of trees\n"

    def load_model_string(self, text: str) -> None:
        """Restore the trees written by :meth:`model_string`."""
        self._header, self._trees, self._booster = None, [], None
        if not text:
            return
        booster = lgb.Booster(model_str=text)
        start = text.index("Tree=0\n")
        self._header = text[:start].rstrip("\n") + "\n"
        pieces = text[start : text.index("end of trees")].split("Tree=")[1:]
        self._trees = [piece.split("\n", 1)[1].rstrip("\n") for piece in pieces]
        if booster.num_trees() != len(self._trees):
            raise ValueError(
                f"invalid potential model: {booster.num_trees()} trees in LightGBM's reading, "
                f"{len(self._trees)} in ours"
            )
        self._booster = booster

    def values(self, states: np.ndarray) -> np.ndarray:
        """Ψ(s, a) for every state and action, shape ``(n_states, n_actions)``."""
        return self.initial_value + self.increment(states, since=0)

    def increment(self, states: np.ndarray, since: int, until: int | None = None) -> np.ndarray:
        """Σ η_t·h_t(s, a) over the trees after the first ``since`` (up to ``until``).

        What Ψ gained since it had ``since`` trees; one LightGBM call over all states
        and actions, whatever the number of trees.
        """
        states = np.asarray(states, dtype=np.float64)
        n = len(states)
        until = self.n_trees if until is None else min(until, self.n_trees)
        if self._booster is None or since >= until or n == 0:
            return np.zeros((n, self.n_actions))
        inputs = self.features(
            np.repeat(states.reshape(n, -1), self.n_actions, axis=0),
            np.tile(np.arange(self.n_actions), n),
        )
        raw = self._booster.predict(
            inputs, raw_score=True, start_iteration=since, num_iteration=until - since,
            num_threads=self.num_threads,
        )
        return raw.reshape(n, self.n_actions)
