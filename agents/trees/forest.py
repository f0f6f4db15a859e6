"""A growing forest of LightGBM regression trees, evaluated by compiled code.

The potential Ψ adds one LightGBM tree per boosting iteration and is evaluated for
every state and action at every env step, so two costs matter: adding a tree, and
summing the trees on a batch of rows. :class:`Forest` parses each tree once, from the
LightGBM model text of the booster that fitted it, into flat node arrays shared by all
trees (grown by doubling, so adding a tree costs its own size, never a re-parse of the
earlier ones), and walks the trees in a loop compiled by numba (``cache=True``: only
the first process after an install or an edit compiles).

Exactness. The sum over the trees in ``[since, until)`` is bit-identical to
``lgb.Booster(model_str=forest.model_string()).predict(X, raw_score=True,
start_iteration=since, num_iteration=until - since)``, because the walk makes the
decisions of LightGBM's ``Tree::GetLeaf`` (``include/LightGBM/tree.h``) and the
trees are added in LightGBM's order, each row's sum starting from 0.0 in float64:

- LightGBM's C API drops a dense feature whose magnitude is at most ``kZeroThreshold``
  (the float ``1e-35f`` widened to double), so that feature reaches the tree as 0.0.
- A numerical node reads its missing type from bits 2-3 of ``decision_type``: NaN
  becomes 0.0 unless the type is NaN; a zero under the type Zero, or a NaN under the
  type NaN, takes the default direction (bit 1, left when set); any other value goes
  left when ``value <= threshold``. Where NaN and zero go is therefore fixed per node
  and computed once, at parsing.
- A categorical node (bit 0, honoured only when the tree has ``num_cat > 0``, as in
  ``GetLeaf``) truncates the value to an int; a negative result goes right, and so do
  NaN and values beyond the int range, which x86's conversion turns into ``INT_MIN``
  (the behaviour of LightGBM's wheels on x86-64, pinned by the tests); other
  categories go left when their bit is set in the node's ``cat_threshold`` bitset.
- A tree of one leaf has no nodes and gives its ``leaf_value`` for every row.

The potential's rows are a state followed by the action index as the last feature.
:meth:`Forest.predict_actions` evaluates all actions of a state in one walk without
materialising the repeated rows: the walk carries the set of actions still together
and splits it only at a node on the action feature, so a node on a state feature is
decided once for all the actions that reach it together.

Speed (``benchmarks/forest_eval.py``). The trees are the outer loop (one tree's nodes
stay in cache while all rows walk it) and each row still gains its trees in order. The
node decision is a function of scalars and the one bitset array: handed all the node
arrays, the compiled helper paid numba's reference counting on each of them at every
node, which made the walk about six times slower. Against LightGBM the gain is largest
on small forests, where its per-call cost dominates; on hundreds of trees both are
bound by the walk itself (a data-dependent branch per node), and a branch-free walk
of four rows in lockstep measured no faster than this walk over the actions.

The model texts are read by :mod:`agents.trees.model_text`, which keeps only what Ψ
needs: single-output models (``num_tree_per_iteration=1``) of constant-leaf trees
summed, not averaged; linear trees and ``average_output`` models (random forests) are
refused.
"""

from __future__ import annotations

import numba
import numpy as np

from agents.trees.model_text import ParsedTree, goes_left, parse_model


class _GrowingArray:
    """A 1-D array appended to in place: capacity doubles when full (amortised O(1))."""

    def __init__(self, dtype: type):
        self._data = np.empty(64, dtype=dtype)
        self.size = 0

    def extend(self, values: np.ndarray) -> None:
        end = self.size + len(values)
        if end > len(self._data):
            grown = np.empty(max(end, 2 * len(self._data)), dtype=self._data.dtype)
            grown[: self.size] = self._data[: self.size]
            self._data = grown
        self._data[self.size : end] = values
        self.size = end

    def view(self) -> np.ndarray:
        return self._data[: self.size]


# The shared arrays, in the order of the tuple the compiled walk unpacks.
_NODE_FIELDS = (
    "split_feature",
    "threshold",
    "kind",
    "left_child",
    "right_child",
    "bitset_start",
    "bitset_words",
)


class Forest:
    """A sum of LightGBM regression trees, appended one model text at a time.

    Node indices are local to their tree, as in LightGBM: ``left_child`` and
    ``right_child`` hold a node index, or ``~leaf`` for a leaf; ``node_start`` and
    ``leaf_start`` (one entry per tree, and one past the last) locate a tree's nodes
    and leaves in the shared arrays; ``bitset_start`` indexes the shared
    ``cat_threshold``.
    """

    def __init__(self) -> None:
        self.n_features: int | None = None
        self._header: str | None = None
        self._texts: list[str] = []
        self._node_start = _GrowingArray(np.int64)
        self._leaf_start = _GrowingArray(np.int64)
        self._node_start.extend(np.zeros(1, dtype=np.int64))
        self._leaf_start.extend(np.zeros(1, dtype=np.int64))
        self._nodes = {
            name: _GrowingArray(np.float64 if name == "threshold" else np.int64)
            for name in _NODE_FIELDS
        }
        self._leaf_value = _GrowingArray(np.float64)
        self._cat_threshold = _GrowingArray(np.uint32)
        self._arrays = self._views()

    @property
    def n_trees(self) -> int:
        return len(self._texts)

    def append(self, model_text: str) -> int:
        """Add the trees of a LightGBM model text, in order; returns how many were added.

        The text is a ``Booster.model_to_string()``: of a one-tree booster after each
        fit, or of a whole saved model (such as :meth:`model_string`). A malformed text,
        or one over a different number of features than the forest's, raises a one-line
        ValueError and leaves the forest unchanged.
        """
        if not isinstance(model_text, str):
            raise ValueError(
                f"invalid LightGBM model text of type {type(model_text).__name__}: expected str"
            )
        header, n_features, trees = parse_model(model_text)
        if self.n_features is not None and n_features != self.n_features:
            raise ValueError(
                f"invalid LightGBM model text: max_feature_idx={n_features - 1}, expected "
                f"{self.n_features - 1} (the forest's)"
            )
        if self._header is None:
            self._header, self.n_features = header, n_features
        for tree in trees:
            self._add(tree)
        self._arrays = self._views()
        return len(trees)

    def _add(self, tree: ParsedTree) -> None:
        for name, array in self._nodes.items():
            values = getattr(tree, name)
            array.extend(values + self._cat_threshold.size if name == "bitset_start" else values)
        self._cat_threshold.extend(tree.cat_threshold)
        self._leaf_value.extend(tree.leaf_value)
        self._node_start.extend(np.array([self._nodes["split_feature"].size]))
        self._leaf_start.extend(np.array([self._leaf_value.size]))
        self._texts.append(tree.text)

    def _views(self) -> tuple:
        """The arrays the compiled walk reads, refreshed after each append."""
        return (
            self._node_start.view(),
            self._leaf_start.view(),
            *(self._nodes[name].view() for name in _NODE_FIELDS),
            self._leaf_value.view(),
            self._cat_threshold.view(),
        )

    def model_string(self) -> str:
        """All trees as one LightGBM model text (empty before the first tree).

        The header is the first appended model's, without ``tree_sizes`` (so LightGBM
        reads the trees one after the other); ``lgb.Booster(model_str=...)`` loads it and
        :meth:`append` on a new forest restores this one.
        """
        if self._header is None:
            return ""
        trees = "".join(f"Tree={k}\n{text}\n\n\n" for k, text in enumerate(self._texts))
        return f"{self._header}\n{trees}end of trees\n"

    def _range(self, since: int, until: int | None) -> tuple[int, int]:
        if not isinstance(since, (int, np.integer)) or since < 0:
            raise ValueError(f"invalid since={since!r}: expected an int >= 0")
        if until is not None and not isinstance(until, (int, np.integer)):
            raise ValueError(f"invalid until={until!r}: expected an int or None")
        until = self.n_trees if until is None else min(int(until), self.n_trees)
        return int(since), until

    def _columns(self, array: np.ndarray, name: str, columns: int | None) -> np.ndarray:
        """``array`` as C-ordered float64 rows of ``columns`` values (any count before a tree)."""
        array = np.ascontiguousarray(array, dtype=np.float64)
        if array.ndim != 2 or (columns is not None and array.shape[1] != columns):
            expected = "n_features" if columns is None else columns
            raise ValueError(f"invalid {name} of shape {array.shape}: expected (n, {expected})")
        return array

    def predict(self, features: np.ndarray, since: int = 0, until: int | None = None) -> np.ndarray:
        """The raw score of each row of ``features`` (n, n_features), summed over the
        trees in ``[since, until)`` (``until`` None or past the end: the last tree).

        Equal bit for bit to LightGBM's ``predict(features, raw_score=True,
        start_iteration=since, num_iteration=until - since)`` on :meth:`model_string`;
        an empty range gives zeros (where LightGBM would read ``num_iteration=0`` as
        "all trees").
        """
        features = self._columns(features, "features", self.n_features)
        since, until = self._range(since, until)
        # Rows as "states" of one action: no feature index reaches the action column
        # ``n_features``, so the walk reads every feature from the row.
        scores = np.zeros((len(features), 1))
        if since < until:
            _add_tree_scores(features, since, until, self._arrays, scores)
        return scores[:, 0]

    def predict_actions(
        self, states: np.ndarray, n_actions: int, since: int = 0, until: int | None = None
    ) -> np.ndarray:
        """The raw score of every (state, action), shape ``(n, n_actions)``.

        Row ``(i, a)`` is ``states[i]`` followed by ``a`` as the last feature, so
        ``states`` has one column fewer than the model; the result equals
        :meth:`predict` of those rows, without building them.
        """
        columns = None if self.n_features is None else self.n_features - 1
        states = self._columns(states, "states", columns)
        since, until = self._range(since, until)
        if not isinstance(n_actions, (int, np.integer)) or n_actions < 1:
            raise ValueError(f"invalid n_actions={n_actions!r}: expected an int >= 1")
        scores = np.zeros((len(states), int(n_actions)))
        if since < until:
            _add_tree_scores(states, since, until, self._arrays, scores)
        return scores


@numba.njit(cache=True)
def _add_tree_scores(states, since, until, forest, scores):
    """scores[i, a] += each tree's leaf for (states[i], a), trees in order.

    A node on a feature below ``states.shape[1]`` reads the state; a node on the next
    feature reads the action. The actions still on the same path are
    ``order[low:high]``; a node on the action partitions them into those going left,
    then right, and the right part waits on a stack. Each split adds a part, so the
    stack never holds more than ``n_actions`` entries.
    """
    (node_start, leaf_start, split_feature, threshold, kind, left_child,
     right_child, bitset_start, bitset_words, leaf_value, bitsets) = forest  # fmt: skip
    n_states, n_state_features = states.shape
    n_actions = scores.shape[1]
    order = np.empty(n_actions, dtype=np.int64)
    waiting = np.empty((n_actions, 3), dtype=np.int64)
    for tree in range(since, until):
        first_node, first_leaf = node_start[tree], leaf_start[tree]
        if node_start[tree + 1] == first_node:
            for row in range(n_states):
                for action in range(n_actions):
                    scores[row, action] += leaf_value[first_leaf]
            continue
        for row in range(n_states):
            for action in range(n_actions):
                order[action] = action
            n_waiting, node, low, high = 0, 0, 0, n_actions
            while True:
                while node >= 0:
                    at = first_node + node
                    node_kind, cut = kind[at], threshold[at]
                    start, words = bitset_start[at], bitset_words[at]
                    feature = split_feature[at]
                    if feature < n_state_features:
                        if goes_left(states[row, feature], node_kind, cut, bitsets, start, words):
                            node = left_child[at]
                        else:
                            node = right_child[at]
                        continue
                    middle = low
                    for k in range(low, high):
                        if goes_left(float(order[k]), node_kind, cut, bitsets, start, words):
                            order[k], order[middle] = order[middle], order[k]
                            middle += 1
                    if middle == low:
                        node = right_child[at]
                    elif middle == high:
                        node = left_child[at]
                    else:
                        waiting[n_waiting] = (right_child[at], middle, high)
                        n_waiting += 1
                        node, high = left_child[at], middle
                value = leaf_value[first_leaf + ~node]
                for k in range(low, high):
                    scores[row, order[k]] += value
                if n_waiting == 0:
                    break
                n_waiting -= 1
                node, low, high = waiting[n_waiting]
