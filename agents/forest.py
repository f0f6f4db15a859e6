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

Only what Ψ needs is read: single-output models (``num_tree_per_iteration=1``) of
constant-leaf trees summed, not averaged; linear trees and ``average_output`` models
(random forests) are refused.
"""

from __future__ import annotations

import re
from typing import NamedTuple

import numba
import numpy as np

# LightGBM's kZeroThreshold: the C++ literal 1e-35f, a float, stored in a double.
ZERO_THRESHOLD = float(np.float32(1e-35))
# A categorical value at or above 2**31 overflows int32; x86 then yields INT_MIN (< 0).
_INT_RANGE_END = 2.0**31
# LightGBM's decision_type: bit 0 categorical, bit 1 default left, bits 2-3 missing type.
_CATEGORICAL = 1
_DEFAULT_LEFT = 2
_MISSING_ZERO = 1
_MISSING_NAN = 2
# The walk's node kind: categorical, or numerical with where NaN and zero go.
_NAN_LEFT = 2
_ZERO_LEFT = 4
_TREE_LINE = re.compile(r"^Tree=(.*)\n", re.MULTILINE)


class _Tree(NamedTuple):
    """One parsed tree: node arrays (empty for a one-leaf tree), leaves, category bitsets.

    ``kind`` is ``_CATEGORICAL`` or the directions of NaN and zero at a numerical
    node; ``bitset_start`` and ``bitset_words`` locate a categorical node's bitset in
    the tree's ``cat_threshold`` (no words for a numerical node).
    """

    text: str
    split_feature: np.ndarray
    threshold: np.ndarray
    kind: np.ndarray
    left_child: np.ndarray
    right_child: np.ndarray
    bitset_start: np.ndarray
    bitset_words: np.ndarray
    leaf_value: np.ndarray
    cat_threshold: np.ndarray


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
        header, n_features, blocks = _split_model_text(model_text)
        if self.n_features is not None and n_features != self.n_features:
            raise ValueError(
                f"invalid LightGBM model text: max_feature_idx={n_features - 1}, expected "
                f"{self.n_features - 1} (the forest's)"
            )
        trees = [_parse_tree(k, block, n_features) for k, block in enumerate(blocks)]
        if self._header is None:
            self._header, self.n_features = header, n_features
        for tree in trees:
            self._add(tree)
        self._arrays = self._views()
        return len(trees)

    def _add(self, tree: _Tree) -> None:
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


def model_feature_infos(text: str) -> list[str]:
    """The ``feature_infos`` of a LightGBM model text's header, one entry per feature, as
    LightGBM wrote them from the data of the model's first fit: ``[min:max]`` of a
    numerical feature, ``-1:c:c:...`` of a categorical one (its NaN bin, then the
    categories it kept, most frequent first; a category seen fewer than
    ``min_data_in_bin`` (3) times, after the two most frequent, is left out), ``none`` for
    a feature of one value."""
    header, n_features, _ = _split_model_text(text)
    fields = dict(line.split("=", 1) for line in header.splitlines() if "=" in line)
    infos = fields.get("feature_infos", "").split()
    if len(infos) != n_features:
        raise _invalid(
            f"feature_infos has {len(infos)} entries, expected {n_features} "
            "(max_feature_idx + 1)"
        )
    return infos


def _invalid(reason: str) -> ValueError:
    return ValueError(f"invalid LightGBM model text: {reason}")


def _split_model_text(text: str) -> tuple[str, int, list[str]]:
    """The header to keep, the number of features, and each tree's text (without Tree=k)."""
    first_tree = _TREE_LINE.search(text)
    end = text.find("end of trees")
    if first_tree is None or end < first_tree.start():
        raise _invalid("expected 'Tree=0' ... 'end of trees' (a Booster.model_to_string())")
    header_lines = [
        line
        for line in text[: first_tree.start()].splitlines()
        if line.strip() and not line.startswith("tree_sizes=")
    ]
    if not header_lines or header_lines[0] != "tree":
        first = header_lines[0] if header_lines else ""
        raise _invalid(f"first line {first!r}, expected 'tree'")
    fields = dict(line.split("=", 1) for line in header_lines if "=" in line)
    if "average_output" in header_lines:
        raise _invalid("average_output (a random forest's mean of trees), expected a sum")
    for key in ("num_class", "num_tree_per_iteration"):
        if fields.get(key, "1") != "1":
            raise _invalid(f"{key}={fields[key]}, expected 1 (one output)")
    try:
        n_features = int(fields["max_feature_idx"]) + 1
    except (KeyError, ValueError):
        raise _invalid(
            f"max_feature_idx={fields.get('max_feature_idx')!r}, expected an int"
        ) from None
    if n_features < 1:
        raise _invalid(f"max_feature_idx={n_features - 1}, expected >= 0")
    pieces = _TREE_LINE.split(text[first_tree.start() : end])
    names, blocks = pieces[1::2], pieces[2::2]
    for k, name in enumerate(names):
        if name.strip() != str(k):
            raise _invalid(f"tree header 'Tree={name}', expected 'Tree={k}'")
    return "\n".join(header_lines) + "\n", n_features, [block.strip("\n") for block in blocks]


def _numbers(fields: dict, key: str, count: int, dtype: type, tree: int) -> np.ndarray:
    """Field ``key`` of tree ``tree`` as ``count`` numbers (``dtype`` int64 or float64)."""
    tokens = fields[key].split()
    if len(tokens) != count:
        raise _invalid(f"tree {tree} has {len(tokens)} {key} values, expected {count}")
    try:
        return np.array(tokens, dtype=dtype)
    except (ValueError, OverflowError):
        raise _invalid(f"tree {tree} {key}={fields[key][:40]!r}, expected numbers") from None


def _parse_tree(index: int, block: str, n_features: int) -> _Tree:
    """One tree's arrays, checked so that the compiled walk stays inside them and ends."""
    fields = {}
    for line in block.splitlines():
        key, sep, value = line.partition("=")
        if not sep:
            raise _invalid(f"tree {index} line {line[:40]!r}, expected key=value")
        fields[key] = value
    for key in ("num_leaves", "num_cat", "leaf_value"):
        if key not in fields:
            raise _invalid(f"tree {index} has no {key}")
    num_leaves, num_cat = (
        int(_numbers(fields, key, 1, np.int64, index)[0]) for key in ("num_leaves", "num_cat")
    )
    if num_leaves < 1 or num_cat < 0:
        raise _invalid(
            f"tree {index} num_leaves={num_leaves} num_cat={num_cat}, expected >= 1, >= 0"
        )
    if fields.get("is_linear", "0") != "0":
        raise _invalid(f"tree {index} is_linear={fields['is_linear']}, expected 0")
    leaf_value = _numbers(fields, "leaf_value", num_leaves, np.float64, index)
    if not np.isfinite(leaf_value).all():
        bad = leaf_value[~np.isfinite(leaf_value)][0]
        raise _invalid(f"tree {index} leaf_value holds {bad}, expected finite numbers")
    if num_leaves == 1:  # LightGBM reads nothing else of a one-leaf tree
        none = np.zeros(0, dtype=np.int64)
        return _Tree(
            block, none, np.zeros(0), none, none, none, none, none, leaf_value,
            cat_threshold=np.zeros(0, dtype=np.uint32),
        )  # fmt: skip
    n_nodes = num_leaves - 1
    for key in ("split_feature", "threshold", "left_child", "right_child"):
        if key not in fields:
            raise _invalid(f"tree {index} has no {key}")
    split_feature = _numbers(fields, "split_feature", n_nodes, np.int64, index)
    threshold = _numbers(fields, "threshold", n_nodes, np.float64, index)
    left_child = _numbers(fields, "left_child", n_nodes, np.int64, index)
    right_child = _numbers(fields, "right_child", n_nodes, np.int64, index)
    decision_type = (
        _numbers(fields, "decision_type", n_nodes, np.int64, index)
        if "decision_type" in fields
        else np.zeros(n_nodes, dtype=np.int64)
    )
    if split_feature.min() < 0 or split_feature.max() >= n_features:
        raise _invalid(f"tree {index} split_feature outside [0, {n_features})")
    if decision_type.min() < 0 or decision_type.max() > 127:
        raise _invalid(f"tree {index} decision_type outside [0, 127] (an int8 of flags)")
    # Every node but the root, and every leaf, must be some node's child exactly once:
    # then the walk from the root meets no cycle and stops at a leaf.
    children = np.concatenate((left_child, right_child))
    if not (
        np.array_equal(np.sort(children[children >= 0]), np.arange(1, n_nodes))
        and np.array_equal(np.sort(~children[children < 0]), np.arange(num_leaves))
    ):
        raise _invalid(f"tree {index} children do not form a tree of {num_leaves} leaves")
    kind = _node_kinds(decision_type, threshold, num_cat)
    bitset_start = np.zeros(n_nodes, dtype=np.int64)
    bitset_words = np.zeros(n_nodes, dtype=np.int64)
    cat_threshold = np.zeros(0, dtype=np.int64)
    if num_cat > 0:
        for key in ("cat_boundaries", "cat_threshold"):
            if key not in fields:
                raise _invalid(f"tree {index} has num_cat={num_cat} but no {key}")
        cat_boundaries = _numbers(fields, "cat_boundaries", num_cat + 1, np.int64, index)
        if cat_boundaries[0] != 0 or np.any(np.diff(cat_boundaries) < 0):
            raise _invalid(f"tree {index} cat_boundaries not rising from 0")
        cat_threshold = _numbers(fields, "cat_threshold", int(cat_boundaries[-1]), np.int64, index)
        if cat_threshold.size and (cat_threshold.min() < 0 or cat_threshold.max() >= 2**32):
            raise _invalid(f"tree {index} cat_threshold outside the uint32 range")
        categorical = kind == _CATEGORICAL
        sets = threshold[categorical]  # a categorical node's threshold is its bitset's index
        if np.any((sets != np.floor(sets)) | (sets < 0) | (sets >= num_cat)):
            raise _invalid(f"tree {index} categorical threshold outside [0, num_cat={num_cat})")
        sets = sets.astype(np.int64)
        bitset_start[categorical] = cat_boundaries[sets]
        bitset_words[categorical] = cat_boundaries[sets + 1] - cat_boundaries[sets]
    return _Tree(
        block, split_feature, threshold, kind, left_child, right_child,
        bitset_start, bitset_words, leaf_value, cat_threshold.astype(np.uint32),
    )  # fmt: skip


def _node_kinds(decision_type: np.ndarray, threshold: np.ndarray, num_cat: int) -> np.ndarray:
    """Each node's kind for the walk, from LightGBM's NumericalDecision rules.

    At a numerical node NaN becomes 0.0 unless the missing type is NaN; then a zero
    under the type Zero, or a NaN under the type NaN, takes the default direction, and
    any other value compares with the threshold. So where NaN and zero go is fixed per
    node, and the walk's common case is one comparison. GetLeaf walks a tree without
    categories (``num_cat == 0``) by numerical decisions only, whatever bit 0 says.
    """
    missing_type = (decision_type >> 2) & 3
    default_left = (decision_type & _DEFAULT_LEFT) > 0
    zero_compares_left = threshold >= 0.0
    nan_left = np.where(
        (missing_type == _MISSING_ZERO) | (missing_type == _MISSING_NAN),
        default_left,
        zero_compares_left,
    )
    zero_left = np.where(missing_type == _MISSING_ZERO, default_left, zero_compares_left)
    kind = _NAN_LEFT * nan_left + _ZERO_LEFT * zero_left
    if num_cat > 0:
        kind[(decision_type & _CATEGORICAL) > 0] = _CATEGORICAL
    return kind.astype(np.int64)


@numba.njit(cache=True)
def _goes_left(value, kind, threshold, bitsets, bitset_start, bitset_words):
    """LightGBM's Tree::Decision for one feature value at a node of these fields."""
    if kind == _CATEGORICAL:
        # NaN fails both comparisons and goes right, as x86's INT_MIN for it does; so do
        # values past int32 (INT_MIN too), which also keeps int() below defined. Values
        # in the zero band truncate to category 0 either way.
        if not (value > -1.0 and value < _INT_RANGE_END):
            return False
        category = int(value)
        word = category // 32
        if word >= bitset_words:
            return False
        return (np.int64(bitsets[bitset_start + word]) >> (category % 32)) & 1 == 1
    if abs(value) > ZERO_THRESHOLD:  # neither NaN nor in the zero band
        return value <= threshold
    if np.isnan(value):
        return (kind & _NAN_LEFT) > 0
    return (kind & _ZERO_LEFT) > 0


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
                        if _goes_left(states[row, feature], node_kind, cut, bitsets, start, words):
                            node = left_child[at]
                        else:
                            node = right_child[at]
                        continue
                    middle = low
                    for k in range(low, high):
                        if _goes_left(float(order[k]), node_kind, cut, bitsets, start, words):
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
