"""The potential function Ψ: an additive model of LightGBM regression trees.

Ψ(s, a) = Ψ0 + Σ_t η_t h_t(s, a)  (paper, section 2.3 and Algorithm 1 lines 2 and 7).

One model serves all actions, as in the paper: a tree's inputs are the raw state
features followed by the action as a categorical feature. Each h_t is one LightGBM
boosting round (the paper's "small, say 1, number of iterations", section 3.3) of
least-squares regression on the gradient labels, from zero (``boost_from_average``
off, so a leaf's value is the mean label of its examples) with ``learning_rate = η_t``,
so that the tree LightGBM stores is already η_t·h_t.

Evaluating Ψ never costs one call per tree, and adding a tree never re-reads the
others: every fitted tree's LightGBM model text is appended to one
:class:`~agents.trees.forest.Forest`, which parses it once and sums all trees in compiled
code, bit-identical to LightGBM's own ``predict`` of the merged model (which
:meth:`TreePotential.model_string` writes, for saving). ``increment(states, since=k)``
sums only the trees after the first k, which lets a caller holding Ψ from k trees ago
bring it up to date cheaply. Ψ is evaluated once per distinct state of a batch when the
batch is large enough to pay for finding them (:data:`DEDUPLICATE_FROM`): the m
trajectories of the authors' protocol (one start state, a deterministic domain, the
greedy sampler) run through the same states, and pooled trajectories repeat states.

A fit that finds no split (fewer than two leaves' worth of examples, or labels that no
split separates) is stored by LightGBM as a one-leaf tree whose value is the mean label,
without the learning rate (LightGBM's constant-tree path skips the shrinkage); the
potential stores η_t times that mean, the η_t·h_t of a least-squares h_t without a split.

Action features (``action_features``, off by default). A state whose features come in
one block per action (Ms. Pac-Man's: per direction, the distance through that move to
the nearest pill, ghost, ...) can name, for every action, the columns of its block.
A row is then that action's block, followed by the whole state and the action,

    x(s, a) = (s[c_a1], ..., s[c_ak], s_1, ..., s_d, a),

so that one split on "the distance to a pill through the move" serves every move,
where on the plain rows a tree must split on the action first and learn each move's
rule from its own examples. An action without a block (an empty list: Ms. Pac-Man's
NEUTRAL) has NaN there, LightGBM's missing value. Ψ is then evaluated on the
materialised rows (:meth:`~agents.trees.forest.Forest.predict`), still bit-identical to
LightGBM's ``predict``; the action stays a categorical feature, the last one.

Continuous actions (the paper's helicopter: "four policy functions simultaneously, each
for an input") use :class:`VectorTreePotential`: one forest per action dimension over
the state alone, Ψ(s) = Ψ0 + Σ_t η_t h_t(s) with h_t(s) in R^k, one tree per dimension
per iteration.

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
import numba
import numpy as np

from agents.trees.forest import Forest
from agents.trees.pruning import backfit_model_text, prune_model_text

LIGHTGBM_MAX_LEAVES = 131072
DEDUPLICATE_FROM = 1024
"""Tree-walks (trees × states × actions) from which Ψ is evaluated once per distinct
state (module docstring): finding the distinct rows costs about 4.5 µs for 50 states, the
walks about 70 ns each, so a batch without repeats loses at most about 6%."""


def unique_rows(states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct rows of a C-ordered float64 ``(n, d)`` array (bytewise equal), in the
    order of their first occurrence, and for every row the index of its distinct row."""
    first, inverse = _distinct_rows(states.view(np.uint64))
    return states[first], inverse


@numba.njit(cache=True)
def _distinct_rows(bits):
    """:func:`unique_rows` on the rows' 64-bit words: one pass, an open-addressing hash
    table of the distinct rows so far (FNV-1a over the words, then MurmurHash3's
    finaliser; linear probing)."""
    n, d = bits.shape
    size = 16
    while size < 2 * n:
        size *= 2
    table = np.full(size, -1, dtype=np.int64)
    first = np.empty(n, dtype=np.int64)
    inverse = np.empty(n, dtype=np.int64)
    distinct = 0
    for row in range(n):
        digest = np.uint64(14695981039346656037)
        for column in range(d):
            digest = (digest ^ bits[row, column]) * np.uint64(1099511628211)
            digest ^= digest >> np.uint64(29)
        # MurmurHash3's finaliser: whole-number states differ only in their high bits.
        digest = (digest ^ (digest >> np.uint64(33))) * np.uint64(0xFF51AFD7ED558CCD)
        digest = (digest ^ (digest >> np.uint64(33))) * np.uint64(0xC4CEB9FE1A85EC53)
        slot = np.int64(digest >> np.uint64(33)) & (size - 1)
        while True:
            known = table[slot]
            if known < 0:
                table[slot] = distinct
                first[distinct] = row
                inverse[row] = distinct
                distinct += 1
                break
            other = first[known]
            same = True
            for column in range(d):
                if bits[row, column] != bits[other, column]:
                    same = False
                    break
            if same:
                inverse[row] = known
                break
            slot = (slot + 1) & (size - 1)
    return first[:distinct], inverse


def fit_one_tree(
    inputs: np.ndarray,
    labels: np.ndarray,
    params: dict,
    categorical: list[int],
    prune_fraction: float = 0.0,
) -> str:
    """One boosting round on ``(inputs, labels)``: the LightGBM model text of its one
    tree, η_t·h_t (a no-split tree's value scaled by η_t: module docstring).

    With ``prune_fraction`` > 0, that share of the examples (drawn with the fit's seed) is
    held out, the tree is grown on the rest, reduced-error pruned on it and its leaves
    refitted on all the examples (:mod:`agents.trees.pruning`), as the authors' WEKA REPTrees
    were (a third held out).
    """
    if prune_fraction > 0:
        held_out = np.random.default_rng(params["seed"]).random(len(labels)) < prune_fraction
        if held_out.any() and not held_out.all():
            text = fit_one_tree(inputs[~held_out], labels[~held_out], params, categorical)
            text = prune_model_text(text, inputs[held_out], labels[held_out])
            return backfit_model_text(text, inputs, labels)
    dataset = lgb.Dataset(
        inputs, labels, categorical_feature=categorical, params={"verbosity": -1}
    )
    text = lgb.train(params, dataset, num_boost_round=1).model_to_string()
    if "\nnum_leaves=1\n" in text:
        text = _with_constant_leaf(text, params["learning_rate"] * float(np.mean(labels)))
    return text


def _with_constant_leaf(text: str, value: float) -> str:
    """A one-leaf model text with its leaf value replaced (repr round-trips the double)."""
    lines = text.split("\n")
    index = next(k for k, line in enumerate(lines) if line.startswith("leaf_value="))
    lines[index] = f"leaf_value={value!r}"
    return "\n".join(lines)


class _TreeSettings:
    """What both potentials keep: Ψ0 and the settings of every tree they fit, LightGBM's
    ``max_depth``, the smallest leaf as a fraction of the examples, the threads, and the
    share of examples held out for pruning (module docstring)."""

    def __init__(
        self,
        initial_value: float,
        max_depth: int = 100,
        min_leaf_fraction: float = 0.005,
        num_threads: int = 1,
        prune_fraction: float = 0.0,
    ):
        self.prune_fraction = float(prune_fraction)
        self.initial_value = float(initial_value)
        self.max_depth = int(max_depth)
        self.min_leaf_fraction = float(min_leaf_fraction)
        self.num_threads = int(num_threads)

    def tree_params(self, labels: np.ndarray, step_size: float, seed: int) -> dict:
        """The LightGBM parameters of one fit on ``labels`` (module docstring: the leaves)."""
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


def action_feature_columns(action_features: list, n_actions: int, state_width: int) -> np.ndarray:
    """The ``(n_actions, k)`` int array of each action's block columns (-1: none), from
    a list of one list of column indices per action, the non-empty ones of one length
    k >= 1 (module docstring); a ValueError naming what is wrong otherwise."""
    if (not isinstance(action_features, (list, tuple)) or len(action_features) != n_actions
            or not all(isinstance(block, (list, tuple)) for block in action_features)):
        raise ValueError(
            f"invalid action_features {action_features!r}: expected a list of {n_actions} "
            "lists of column indices, one per action"
        )
    widths = {len(block) for block in action_features if len(block)}
    if len(widths) != 1:
        raise ValueError(
            f"invalid action_features {action_features!r}: expected the non-empty blocks "
            "to have one length"
        )
    columns = np.full((n_actions, widths.pop()), -1, dtype=np.int64)
    for action, block in enumerate(action_features):
        for k, column in enumerate(block):
            if isinstance(column, bool) or not isinstance(column, (int, np.integer)) or not (
                0 <= column < state_width
            ):
                raise ValueError(
                    f"invalid action_features column {column!r} of action {action}: "
                    f"expected an int in [0, {state_width})"
                )
            columns[action, k] = column
    return columns


class TreePotential(_TreeSettings):
    """Ψ over ``n_actions`` discrete actions, grown one tree at a time."""

    def __init__(
        self,
        n_actions: int,
        initial_value: float = 1.0,
        action_columns: np.ndarray | None = None,
        **tree_settings,
    ):
        """``action_columns``: each action's block columns, from
        :func:`action_feature_columns` (None: rows are the state and the action);
        ``tree_settings``: those of :class:`_TreeSettings` (depth, leaves, threads, pruning)."""
        super().__init__(initial_value, **tree_settings)
        self.n_actions = int(n_actions)
        self.action_columns = action_columns
        self._forest = Forest()

    @property
    def n_trees(self) -> int:
        return self._forest.n_trees

    def features(self, states: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """The model's input rows: the action's block if there are action features,
        then the raw state features, then the action."""
        actions = np.asarray(actions)
        states = np.asarray(states, dtype=np.float64).reshape(len(actions), -1)
        if self.action_columns is None:
            return np.column_stack((states, actions.astype(np.float64)))
        columns = self.action_columns[actions]
        block = np.take_along_axis(states, np.maximum(columns, 0), axis=1)
        block[columns < 0] = np.nan
        return np.column_stack((block, states, actions.astype(np.float64)))

    def fit_tree(
        self,
        states: np.ndarray,
        actions: np.ndarray,
        labels: np.ndarray,
        step_size: float,
        seed: int,
    ) -> str | None:
        """Fit h_t to the labels (Algorithm 1 line 6) and add η_t·h_t to Ψ (line 7).

        Returns the LightGBM model text of η_t·h_t alone (``lgb.Booster(model_str=...)``
        reads it). When every label is zero (no
        trajectory's reward differs from the baseline, as before any trajectory has
        reached the goal) the least-squares fit is h_t ≡ 0: it changes neither Ψ nor
        the policy, so no tree is fitted or stored, and None is returned. Skipping it
        keeps those iterations' sampling free of tree evaluations.
        """
        inputs = self.features(states, actions)
        labels = np.asarray(labels, dtype=np.float64)
        if not labels.any():
            return None
        text = fit_one_tree(
            inputs, labels, self.tree_params(labels, step_size, seed), [inputs.shape[1] - 1],
            self.prune_fraction,
        )
        self._forest.append(text)
        return text

    def model_string(self) -> str:
        """All trees as one LightGBM model (empty string before the first tree)."""
        return self._forest.model_string()

    def state(self) -> dict:
        """What a file keeps of Ψ besides Ψ0 (:mod:`agents.trees.saved` reads it back)."""
        columns = self.action_columns
        return {
            "n_actions": self.n_actions,
            "action_columns": None if columns is None else columns.tolist(),
            "model": self.model_string(),
        }

    def load_model_string(self, text: str) -> None:
        """Restore the trees written by :meth:`model_string`."""
        forest = Forest()
        if text:
            forest.append(text)
        self._forest = forest

    def values(self, states: np.ndarray) -> np.ndarray:
        """Ψ(s, a) for every state and action, shape ``(n_states, n_actions)``."""
        return self.initial_value + self.increment(states, since=0)

    def increment(self, states: np.ndarray, since: int, until: int | None = None) -> np.ndarray:
        """Σ η_t·h_t(s, a) over the trees after the first ``since`` (up to ``until``).

        What Ψ gained since it had ``since`` trees, for all states and actions at once.
        """
        states = np.ascontiguousarray(states, dtype=np.float64).reshape(len(states), -1)
        trees = min(self.n_trees, self.n_trees if until is None else until) - since
        if trees <= 0:
            return np.zeros((len(states), self.n_actions))
        if trees * len(states) * self.n_actions >= DEDUPLICATE_FROM:
            unique, inverse = unique_rows(states)
            if len(unique) < len(states):
                return self._scores(unique, since, until)[inverse]
        return self._scores(states, since, until)

    def _scores(self, states: np.ndarray, since: int, until: int | None) -> np.ndarray:
        if self.action_columns is None:
            return self._forest.predict_actions(states, self.n_actions, since, until)
        actions = np.tile(np.arange(self.n_actions), len(states))
        rows = self.features(np.repeat(states, self.n_actions, axis=0), actions)
        return self._forest.predict(rows, since, until).reshape(len(states), self.n_actions)


class VectorTreePotential(_TreeSettings):
    """Ψ(s) in R^k for continuous actions: one forest per action dimension (module docstring)."""

    def __init__(self, n_outputs: int, initial_value: float = 0.0, **tree_settings):
        """``tree_settings``: those of :class:`_TreeSettings` (depth, leaves, threads, pruning)."""
        super().__init__(initial_value, **tree_settings)
        self.n_outputs = int(n_outputs)
        self._forests = [Forest() for _ in range(self.n_outputs)]

    @property
    def n_trees(self) -> int:
        """Boosting iterations so far (each added one tree per dimension)."""
        return self._forests[0].n_trees

    def fit_tree(
        self, states: np.ndarray, labels: np.ndarray, step_size: float, seed: int
    ) -> None:
        """Fit h_t,k to the labels of every dimension k, ``labels`` of shape ``(n, k)``,
        and add η_t·h_t to Ψ; an all-zero column fits h_t,k ≡ 0 (a constant zero tree)."""
        states = np.asarray(states, dtype=np.float64).reshape(len(labels), -1)
        labels = np.asarray(labels, dtype=np.float64).reshape(len(states), self.n_outputs)
        params = self.tree_params(labels, step_size, seed)
        for forest, column in zip(self._forests, labels.T, strict=True):
            forest.append(fit_one_tree(states, column, params, [], self.prune_fraction))

    def values(self, states: np.ndarray) -> np.ndarray:
        """Ψ(s) for every state, shape ``(n_states, n_outputs)``."""
        return self.initial_value + self.increment(states, since=0)

    def increment(self, states: np.ndarray, since: int, until: int | None = None) -> np.ndarray:
        states = np.asarray(states, dtype=np.float64)
        states = states.reshape(len(states), -1)
        if self.n_trees == 0:
            return np.zeros((len(states), self.n_outputs))
        return np.column_stack(
            [forest.predict(states, since, until) for forest in self._forests]
        )

    def model_strings(self) -> list[str]:
        """One LightGBM model per dimension (empty strings before the first iteration)."""
        return [forest.model_string() for forest in self._forests]

    def state(self) -> dict:
        """What a file keeps of Ψ besides Ψ0 and the action box (:mod:`agents.trees.saved`)."""
        return {"models": self.model_strings()}

    def load_model_strings(self, texts: list[str]) -> None:
        """Restore the forests written by :meth:`model_strings`."""
        if len(texts) != self.n_outputs:
            raise ValueError(
                f"invalid potential: {len(texts)} models, expected {self.n_outputs}"
            )
        forests = [Forest() for _ in texts]
        for forest, text in zip(forests, texts, strict=True):
            if text:
                forest.append(text)
        if len({forest.n_trees for forest in forests}) != 1:
            raise ValueError("invalid potential: its dimensions hold different numbers of trees")
        self._forests = forests
