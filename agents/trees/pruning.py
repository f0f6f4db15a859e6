"""Reduced-error pruning of a one-tree LightGBM regression model, as WEKA's REPTree prunes.

The PolicyBoost authors fitted each h_t with WEKA's REPTree, which grows a regression tree
on part of the examples and prunes it on a held-out part; LightGBM grows its trees and
never prunes them, so on noisy labels its leaves fit the noise. :func:`prune_model_text`
takes the model text of one LightGBM tree and a held-out pruning set and returns the model
text of the reduced-error-pruned tree, loadable by ``lgb.Booster(model_str=...)`` and by
:meth:`agents.trees.forest.Forest.append`; :func:`backfit_model_text` then refits its leaves on
all the examples, REPTree's last step.

Pruning. Every pruning example is routed down the tree by the node decision of
:func:`agents.trees.model_text.goes_left` (LightGBM's ``Tree::Decision``: missing types,
default directions, the zero band and categorical bitsets), so it reaches the leaf
``Booster.predict`` would give it. Then the internal nodes are visited bottom-up, each
after its children: a node's squared error on the pruning examples that reach it, with
its already-pruned subtree predicting them, is compared with the error of the node made a
leaf, and the subtree is replaced by that leaf when the leaf's error is not larger. That
is REPTree's rule (``errorTree >= holdOutError``): a tie prunes, fewer nodes for the same
error. A node that no pruning example reaches has error 0 either way and is pruned too:
as in REPTree, the held-out data give no evidence for its split. So an empty pruning set
prunes the tree to its root, and a one-leaf tree is returned as it is. The pass is
compiled (numba), and it sums each node's errors as ``np.sum`` would, pairwise and bit
for bit, so its decisions, near-ties included, are those of the numpy loop it replaced.

Scale. The labels are those the tree was fitted to (the gradient labels of h_t), and the
tree's outputs are η·h (LightGBM shrinks the leaves by the learning rate), so the errors
are taken between the outputs and ``shrinkage`` times the labels: the same ranking as
REPTree's errors of h against the labels, scaled by η². LightGBM writes ``shrinkage`` with
six significant digits, so for a learning rate such as 0.123456789 the labels are scaled
by 0.123457, a relative change of at most 5e-6 that moves no decision but near-ties.

The value of a node made a leaf is the node's output as LightGBM stored it,
``internal_value``. LightGBM stores it already shrunk by the learning rate, like the leaf
values (checked, ``tests/test_pruning.py``: fitted with learning rate 0.3, the root's
``internal_value`` is 0.3 times the mean label), but writes it with six significant digits
(``ArrayToStringFast``) where leaf values have seventeen, so the new leaf is within 5e-6
(relative) of the node's exact output. The leaves below cannot give it more precisely: a
node made by a categorical split holds -ηG/(H + cat_l2) (LightGBM regularises the outputs
of categorical splits by ``cat_l2``), not the weighted mean of its leaves.

The written tree. Surviving internal nodes keep their relative order, and the leaves are
ordered by the smallest original leaf index under each: LightGBM numbers nodes and leaves
in the order it made the splits (a split leaf's left child keeps its index), so the pruned
tree is numbered as LightGBM would have numbered the tree had it stopped at the surviving
splits. Surviving categorical nodes keep their bitsets, in order, and their ``threshold``
becomes the bitset's new index. Numbers are copied as LightGBM wrote them; a new leaf
takes its node's ``internal_value`` and ``internal_count`` and, as ``leaf_weight``, the
exact sum (``math.fsum``, written with ``repr``) of the weights of the leaves it replaces.
A tree pruned to its root is written in LightGBM's one-leaf format (empty node arrays and
``leaf_weight``). The header loses ``tree_sizes`` (LightGBM then reads the trees one after
the other, as for :meth:`~agents.trees.forest.Forest.model_string`), and the trailer loses
``feature_importances``, LightGBM's count of the unpruned splits, which it writes for
people and never reads back; the parameters stay.
"""

from __future__ import annotations

import math
import re

import numba
import numpy as np

from agents.trees.model_text import (
    CATEGORICAL,
    goes_left,
    invalid_model_text,
    parse_tree,
    split_model,
    tree_numbers,
)

# The per-node and per-leaf fields LightGBM 4 writes, in its order; a tree with any other
# field (one this module would not know how to renumber) is refused.
_NODE_FIELDS = (
    "split_feature", "split_gain", "threshold", "decision_type", "left_child", "right_child",
)  # fmt: skip
_LEAF_FIELDS = ("leaf_value", "leaf_weight", "leaf_count")
_INTERNAL_FIELDS = ("internal_value", "internal_weight", "internal_count")
_CATEGORY_FIELDS = ("cat_boundaries", "cat_threshold")
_KNOWN_FIELDS = frozenset(
    ("num_leaves", "num_cat", *_NODE_FIELDS, *_LEAF_FIELDS, *_INTERNAL_FIELDS,
     *_CATEGORY_FIELDS, "is_linear", "shrinkage")
)  # fmt: skip
_IMPORTANCES = re.compile(r"\nfeature_importances:\n(?:[^\n]+\n)*")


def prune_model_text(model_text: str, inputs: np.ndarray, labels: np.ndarray) -> str:
    """The model text of ``model_text``'s one tree after reduced-error pruning on the
    pruning set ``(inputs, labels)`` (module docstring: the rule and the written tree).

    ``model_text`` is a ``Booster.model_to_string()`` of one regression tree (one boosting
    round, leaf values already shrunk); ``inputs`` is ``(n, n_features)`` in the model's
    column layout (NaN is a missing value), ``labels`` ``(n,)`` the finite targets of the
    fit, not shrunk (module docstring: scale). A malformed text,
    a text of more than one tree, or pruning data of the wrong shape raise a one-line
    ValueError.
    """
    header, n_features, blocks = split_model(model_text)
    if len(blocks) != 1:
        raise invalid_model_text(f"{len(blocks)} trees, expected 1 (one boosting round)")
    tree = parse_tree(0, blocks[0], n_features)
    inputs = np.ascontiguousarray(inputs, dtype=np.float64)
    if inputs.ndim != 2 or inputs.shape[1] != n_features:
        raise ValueError(f"invalid inputs of shape {inputs.shape}: expected (n, {n_features})")
    labels = np.asarray(labels, dtype=np.float64)
    if labels.shape != (len(inputs),):
        raise ValueError(f"invalid labels of shape {labels.shape}: expected ({len(inputs)},)")
    if not np.all(np.isfinite(labels)):
        bad = int(np.flatnonzero(~np.isfinite(labels))[0])
        raise ValueError(f"invalid labels: labels[{bad}]={float(labels[bad])}, expected finite")
    n_leaves = len(tree.leaf_value)
    if n_leaves == 1:
        return model_text
    tokens = _tokens(blocks[0], n_leaves)
    internal_value = np.array(tokens["internal_value"], dtype=np.float64)
    leaf_of_row = _leaves_of_rows(
        inputs, tree.split_feature, tree.threshold, tree.kind, tree.left_child,
        tree.right_child, tree.cat_threshold, tree.bitset_start, tree.bitset_words,
    )  # fmt: skip
    # The outputs are η·h, so the errors are taken against η·labels (module docstring).
    targets = float(tokens["shrinkage"][0]) * labels
    pruned = _pruned_nodes(tree, internal_value, leaf_of_row, targets)
    trailer = _IMPORTANCES.sub("", model_text[model_text.find("end of trees") :], count=1)
    return f"{header}\nTree=0\n{_tree_block(tree, tokens, pruned)}\n\n\n{trailer}"


def _tokens(block: str, n_leaves: int) -> dict[str, list[str]]:
    """Each field of a tree of ``n_leaves`` leaves as its tokens, the fields the pruned tree
    copies checked to be numbers (``parse_tree`` checked the others)."""
    fields = dict(line.split("=", 1) for line in block.splitlines())
    unknown = sorted(set(fields) - _KNOWN_FIELDS)
    if unknown:
        raise invalid_model_text(f"tree field {unknown[0]!r} unknown to the pruner")
    counts = {key: n_leaves - 1 for key in ("split_gain", "decision_type", *_INTERNAL_FIELDS)}
    counts.update({key: n_leaves for key in _LEAF_FIELDS}, shrinkage=1)
    for key, count in counts.items():
        if key not in fields:
            raise invalid_model_text(f"tree 0 has no {key}")
        tree_numbers(fields, key, count, np.float64, 0)
    return {key: value.split() for key, value in fields.items()}


@numba.njit(cache=True)
def _leaves_of_rows(
    inputs, split_feature, threshold, kind, left_child, right_child, bitsets, bitset_start,
    bitset_words,
):  # fmt: skip
    """The leaf each row reaches, walking the tree with LightGBM's decisions."""
    leaves = np.empty(len(inputs), dtype=np.int64)
    for row in range(len(inputs)):
        node = 0
        while node >= 0:
            value = inputs[row, split_feature[node]]
            if goes_left(
                value, kind[node], threshold[node], bitsets, bitset_start[node], bitset_words[node]
            ):
                node = left_child[node]
            else:
                node = right_child[node]
        leaves[row] = ~node
    return leaves


def _pruned_nodes(tree, internal_value, leaf_of_row, targets) -> np.ndarray:
    """Whether each internal node is made a leaf, by REPTree's rule (module docstring).

    A node's examples are those of its left child followed by those of its right child,
    a leaf's in ``np.argsort`` order; laid out leaf by leaf from left to right, every
    node's examples are one contiguous range, over which :func:`_prune` sums the errors.
    """
    n_leaves = len(tree.leaf_value)
    leaf_start = np.zeros(n_leaves + 1, dtype=np.int64)
    np.cumsum(np.bincount(leaf_of_row, minlength=n_leaves), out=leaf_start[1:])
    return _prune(
        tree.left_child, tree.right_child, tree.leaf_value, internal_value,
        np.argsort(leaf_of_row), leaf_start, targets,
    )  # fmt: skip


@numba.njit(cache=True)
def _pairwise_sum(values, start, n):
    """``np.sum(values[start:start + n])`` bit for bit: numpy's pairwise summation of a
    contiguous float64 array (eight accumulators in blocks up to 128, halves above)."""
    if n < 8:
        total = 0.0
        for i in range(start, start + n):
            total += values[i]
        return total
    if n <= 128:
        r = values[start : start + 8].copy()
        end = n - n % 8
        for i in range(8, end, 8):
            for j in range(8):
                r[j] += values[start + i + j]
        total = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
        for i in range(end, n):
            total += values[start + i]
        return total
    half = n // 2
    half -= half % 8
    return _pairwise_sum(values, start, half) + _pairwise_sum(values, start + half, n - half)


@numba.njit(cache=True)
def _prune(left_child, right_child, leaf_value, internal_value, by_leaf, leaf_start, targets):
    """The flags of :func:`_pruned_nodes`: the nodes visited each after its children,
    their squared errors summed as ``np.sum`` sums them."""
    n_nodes, n_rows = len(left_child), len(by_leaf)
    # Preorder, left child first, so the leaves come up from left to right and lay out
    # their examples (target, prediction so far) in the order the nodes concatenate them.
    order = np.empty(n_nodes, dtype=np.int64)
    target = np.empty(n_rows, dtype=np.float64)
    prediction = np.empty(n_rows, dtype=np.float64)
    leaf_low = np.empty(len(leaf_value), dtype=np.int64)
    stack = [0]
    visited = filled = 0
    while stack:
        child = stack.pop()
        if child >= 0:
            order[visited] = child
            visited += 1
            stack.append(right_child[child])
            stack.append(left_child[child])
            continue
        leaf = ~child
        leaf_low[leaf] = filled
        for k in range(leaf_start[leaf], leaf_start[leaf + 1]):
            target[filled] = targets[by_leaf[k]]
            prediction[filled] = leaf_value[leaf]
            filled += 1
    low = np.empty(n_nodes, dtype=np.int64)
    high = np.empty(n_nodes, dtype=np.int64)
    squares = np.empty(n_rows, dtype=np.float64)
    pruned = np.zeros(n_nodes, dtype=np.bool_)
    for node in order[::-1]:
        left, right = left_child[node], right_child[node]
        low[node] = low[left] if left >= 0 else leaf_low[~left]
        if right >= 0:
            high[node] = high[right]
        else:
            high[node] = leaf_low[~right] + leaf_start[~right + 1] - leaf_start[~right]
        start, n = low[node], high[node] - low[node]
        for k in range(start, start + n):
            squares[k] = (target[k] - prediction[k]) ** 2
        subtree_error = _pairwise_sum(squares, start, n)
        for k in range(start, start + n):
            squares[k] = (target[k] - internal_value[node]) ** 2
        leaf_error = _pairwise_sum(squares, start, n)
        if leaf_error <= subtree_error:
            pruned[node] = True
            prediction[start : start + n] = internal_value[node]
    return pruned


def _leaves_under(node: int, left_child: np.ndarray, right_child: np.ndarray) -> list[int]:
    """The leaves of the subtree at ``node``."""
    leaves, stack = [], [node]
    while stack:
        at = stack.pop()
        for child in (left_child[at], right_child[at]):
            if child >= 0:
                stack.append(child)
            else:
                leaves.append(~child)
    return leaves


def _tree_block(tree, tokens: dict[str, list[str]], pruned: np.ndarray) -> str:
    """The pruned tree's fields as LightGBM writes them (module docstring: the numbering)."""
    left_child, right_child = tree.left_child, tree.right_child
    kept, stack = [], [0]
    while stack:
        node = stack.pop()
        if not pruned[node]:
            kept.append(node)
            stack.extend(child for child in (left_child[node], right_child[node]) if child >= 0)
    if not kept:  # the root pruned: LightGBM's one-leaf tree, which has no leaf_weight
        fields = {key: [] for key in (*_NODE_FIELDS, *_INTERNAL_FIELDS, "leaf_weight")}
        fields["leaf_value"] = [tokens["internal_value"][0]]
        fields["leaf_count"] = [tokens["internal_count"][0]]
        return _block(fields, 1, [], tokens["shrinkage"][0])
    kept.sort()
    new_node = {old: new for new, old in enumerate(kept)}
    # A leaf of the pruned tree is an original leaf, ~leaf, or a pruned node, node >= 0:
    # either way a child of a kept node, ordered by the first original leaf under it.
    ends = [
        child
        for node in kept
        for child in (left_child[node], right_child[node])
        if child < 0 or pruned[child]
    ]
    under = {
        end: [~end] if end < 0 else _leaves_under(end, left_child, right_child) for end in ends
    }
    ends.sort(key=lambda end: min(under[end]))
    new_leaf = {end: new for new, end in enumerate(ends)}

    def reference(child: int) -> str:
        return str(~new_leaf[child] if child in new_leaf else new_node[child])

    fields = {
        key: [tokens[key][node] for node in kept] for key in (*_NODE_FIELDS, *_INTERNAL_FIELDS)
    }
    fields["left_child"] = [reference(left_child[node]) for node in kept]
    fields["right_child"] = [reference(right_child[node]) for node in kept]
    fields.update({key: [] for key in _LEAF_FIELDS})
    for end in ends:
        if end < 0:
            for key in _LEAF_FIELDS:
                fields[key].append(tokens[key][~end])
        else:
            weight = math.fsum(float(tokens["leaf_weight"][leaf]) for leaf in under[end])
            fields["leaf_value"].append(tokens["internal_value"][end])
            fields["leaf_weight"].append(repr(weight))
            fields["leaf_count"].append(tokens["internal_count"][end])
    # A categorical node's threshold indexes its bitset: the kept ones keep their order.
    categorical = sorted(
        (node for node in kept if tree.kind[node] == CATEGORICAL),
        key=lambda node: tree.threshold[node],
    )
    boundaries = [int(word) for word in tokens.get("cat_boundaries", ["0"])]
    bitsets = []
    for index, node in enumerate(categorical):
        old = int(tree.threshold[node])
        bitsets.append(tokens["cat_threshold"][boundaries[old] : boundaries[old + 1]])
        fields["threshold"][new_node[node]] = str(index)
    return _block(fields, len(ends), bitsets, tokens["shrinkage"][0])


def _block(fields: dict[str, list[str]], n_leaves: int, bitsets: list, shrinkage: str) -> str:
    """A tree's text in LightGBM's field order, the categories' fields only if it has any."""
    lines = [f"num_leaves={n_leaves}", f"num_cat={len(bitsets)}"]
    keys = (*_NODE_FIELDS, *_LEAF_FIELDS, *_INTERNAL_FIELDS)
    lines += [f"{key}={' '.join(fields[key])}" for key in keys]
    if bitsets:
        boundaries = np.cumsum([0] + [len(words) for words in bitsets])
        lines.append(f"cat_boundaries={' '.join(map(str, boundaries))}")
        lines.append(f"cat_threshold={' '.join(word for words in bitsets for word in words)}")
    lines += ["is_linear=0", f"shrinkage={shrinkage}"]
    return "\n".join(lines)


def backfit_model_text(model_text: str, inputs: np.ndarray, labels: np.ndarray) -> str:
    """``model_text``'s one tree with every leaf's value refitted on ``(inputs, labels)``.

    REPTree's last step (``backfitHoldOutSet``): after pruning on the held-out part, the
    node predictions are recomputed from all the examples, the held-out ones included.
    Here each leaf's value becomes the tree's shrinkage times the mean label of the
    examples that reach it (a leaf that none reach keeps its value), written with
    ``repr`` so it round-trips; the splits are unchanged. A one-leaf tree is returned as
    it is (its value is already η_t times the mean label of its fit).
    """
    _, n_features, blocks = split_model(model_text)
    if len(blocks) != 1:
        raise invalid_model_text(f"{len(blocks)} trees, expected 1 (one boosting round)")
    tree = parse_tree(0, blocks[0], n_features)
    if len(tree.leaf_value) == 1:
        return model_text
    inputs = np.ascontiguousarray(inputs, dtype=np.float64)
    labels = np.asarray(labels, dtype=np.float64)
    if inputs.ndim != 2 or inputs.shape[1] != n_features or labels.shape != (len(inputs),):
        raise ValueError(
            f"invalid backfit data of shapes {inputs.shape} and {labels.shape}: expected "
            f"(n, {n_features}) and (n,)"
        )
    tokens = _tokens(blocks[0], len(tree.leaf_value))
    shrinkage = float(tokens["shrinkage"][0])
    leaf_of_row = _leaves_of_rows(
        inputs, tree.split_feature, tree.threshold, tree.kind, tree.left_child,
        tree.right_child, tree.cat_threshold, tree.bitset_start, tree.bitset_words,
    )  # fmt: skip
    counts = np.bincount(leaf_of_row, minlength=len(tree.leaf_value))
    sums = np.bincount(leaf_of_row, weights=labels, minlength=len(tree.leaf_value))
    values = [
        repr(float(shrinkage * sums[leaf] / counts[leaf]))
        if counts[leaf]
        else tokens["leaf_value"][leaf]
        for leaf in range(len(tree.leaf_value))
    ]
    block = "\n".join(
        f"leaf_value={' '.join(values)}" if line.startswith("leaf_value=") else line
        for line in blocks[0].splitlines()
    )
    start = model_text.index("Tree=0\n") + len("Tree=0\n")
    end = start + len(blocks[0].rstrip("\n"))
    return model_text[:start] + block + model_text[end:]
