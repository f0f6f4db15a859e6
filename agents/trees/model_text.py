"""LightGBM's model text, read: the public parser of what ``Booster.model_to_string()``
writes, for the compiled forest (:mod:`agents.trees.forest`) and the pruner
(:mod:`agents.trees.pruning`).

The format read (LightGBM 4's ``GBDT::SaveModelToString``), a header, the trees, a
trailer::

    tree
    version=v4
    num_class=1
    num_tree_per_iteration=1
    max_feature_idx=3                   # features 0..3
    feature_infos=[-1:11] -1:0:1:2 none # per feature: [min:max], -1:categories..., none
    tree_sizes=...                      # dropped: the trees are read one after another

    Tree=0
    num_leaves=3
    num_cat=0
    split_feature=0 1                   # per internal node (num_leaves - 1 of them)
    threshold=5.5 0.25
    decision_type=2 0                   # bit 0 categorical, bit 1 default left,
                                        # bits 2-3 missing type (0 none, 1 zero, 2 NaN)
    left_child=1 -1                     # a node index, or ~leaf for a leaf
    right_child=-2 -3
    leaf_value=0.1 -0.2 0.3             # per leaf, already shrunk by the learning rate
    ...                                 # gains, weights, counts, internal values
    is_linear=0
    shrinkage=0.1

    end of trees
    ...                                 # feature importances, parameters

A categorical tree (``num_cat > 0``) adds ``cat_boundaries`` (``num_cat + 1`` rising
offsets from 0) and ``cat_threshold`` (the uint32 words of every categorical node's
bitset); a categorical node's ``threshold`` is the index of its bitset. A tree of one
leaf has only ``num_leaves=1``, ``num_cat`` and its ``leaf_value``.

The API: :func:`split_model` (the header kept, the number of features, each tree's
text), :func:`parse_tree` (one tree's arrays, :class:`ParsedTree`), :func:`parse_model`
(both at once), :func:`model_feature_infos` (the header's ``feature_infos``), and
:func:`goes_left`, LightGBM's node decision (``Tree::Decision``) on the parsed kinds.
Only what a sum of trees needs is read: single-output models
(``num_tree_per_iteration=1``) of constant-leaf trees, summed; linear trees and
``average_output`` models (random forests) are refused. Every problem is a one-line
``ValueError`` (:func:`invalid_model_text`): ``invalid LightGBM model text: ...``.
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
CATEGORICAL = 1
_DEFAULT_LEFT = 2
_MISSING_ZERO = 1
_MISSING_NAN = 2
# The walk's node kind: categorical, or numerical with where NaN and zero go.
_NAN_LEFT = 2
_ZERO_LEFT = 4
_TREE_LINE = re.compile(r"^Tree=(.*)\n", re.MULTILINE)


class ParsedTree(NamedTuple):
    """One parsed tree: node arrays (empty for a one-leaf tree), leaves, category bitsets.

    ``kind`` is ``CATEGORICAL`` or the directions of NaN and zero at a numerical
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


class SplitModel(NamedTuple):
    """A model text cut in parts (:func:`split_model`)."""

    header: str
    n_features: int
    blocks: list[str]


class ParsedModel(NamedTuple):
    """A model text parsed (:func:`parse_model`): its header, features and trees."""

    header: str
    n_features: int
    trees: list[ParsedTree]


def model_feature_infos(text: str) -> list[str]:
    """The ``feature_infos`` of a LightGBM model text's header, one entry per feature, as
    LightGBM wrote them from the data of the model's first fit: ``[min:max]`` of a
    numerical feature, ``-1:c:c:...`` of a categorical one (its NaN bin, then the
    categories it kept, most frequent first; a category seen fewer than
    ``min_data_in_bin`` (3) times, after the two most frequent, is left out), ``none`` for
    a feature of one value."""
    header, n_features, _ = split_model(text)
    fields = dict(line.split("=", 1) for line in header.splitlines() if "=" in line)
    infos = fields.get("feature_infos", "").split()
    if len(infos) != n_features:
        raise invalid_model_text(
            f"feature_infos has {len(infos)} entries, expected {n_features} "
            "(max_feature_idx + 1)"
        )
    return infos


def invalid_model_text(reason: str) -> ValueError:
    return ValueError(f"invalid LightGBM model text: {reason}")


def split_model(text: str) -> SplitModel:
    """The header to keep (without ``tree_sizes``), the number of features, and each
    tree's text without its ``Tree=k`` line, checked as far as the module docstring's
    header goes (the trees are :func:`parse_tree`'s)."""
    first_tree = _TREE_LINE.search(text)
    end = text.find("end of trees")
    if first_tree is None or end < first_tree.start():
        raise invalid_model_text(
            "expected 'Tree=0' ... 'end of trees' (a Booster.model_to_string())"
        )
    header_lines = [
        line
        for line in text[: first_tree.start()].splitlines()
        if line.strip() and not line.startswith("tree_sizes=")
    ]
    if not header_lines or header_lines[0] != "tree":
        first = header_lines[0] if header_lines else ""
        raise invalid_model_text(f"first line {first!r}, expected 'tree'")
    fields = dict(line.split("=", 1) for line in header_lines if "=" in line)
    if "average_output" in header_lines:
        raise invalid_model_text("average_output (a random forest's mean of trees), expected a sum")
    for key in ("num_class", "num_tree_per_iteration"):
        if fields.get(key, "1") != "1":
            raise invalid_model_text(f"{key}={fields[key]}, expected 1 (one output)")
    try:
        n_features = int(fields["max_feature_idx"]) + 1
    except (KeyError, ValueError):
        raise invalid_model_text(
            f"max_feature_idx={fields.get('max_feature_idx')!r}, expected an int"
        ) from None
    if n_features < 1:
        raise invalid_model_text(f"max_feature_idx={n_features - 1}, expected >= 0")
    pieces = _TREE_LINE.split(text[first_tree.start() : end])
    names, blocks = pieces[1::2], pieces[2::2]
    for k, name in enumerate(names):
        if name.strip() != str(k):
            raise invalid_model_text(f"tree header 'Tree={name}', expected 'Tree={k}'")
    return SplitModel(
        "\n".join(header_lines) + "\n", n_features, [block.strip("\n") for block in blocks]
    )


def tree_numbers(fields: dict, key: str, count: int, dtype: type, tree: int) -> np.ndarray:
    """Field ``key`` of tree ``tree`` as ``count`` numbers (``dtype`` int64 or float64)."""
    tokens = fields[key].split()
    if len(tokens) != count:
        raise invalid_model_text(f"tree {tree} has {len(tokens)} {key} values, expected {count}")
    try:
        return np.array(tokens, dtype=dtype)
    except (ValueError, OverflowError):
        raise invalid_model_text(
            f"tree {tree} {key}={fields[key][:40]!r}, expected numbers"
        ) from None


def parse_tree(index: int, block: str, n_features: int) -> ParsedTree:
    """Tree ``index`` of a model over ``n_features`` features, from its text ``block``
    (one of :func:`split_model`'s blocks): its arrays, checked so that a walk from the
    root stays inside them and ends at a leaf (module docstring)."""
    fields = {}
    for line in block.splitlines():
        key, sep, value = line.partition("=")
        if not sep:
            raise invalid_model_text(f"tree {index} line {line[:40]!r}, expected key=value")
        fields[key] = value
    for key in ("num_leaves", "num_cat", "leaf_value"):
        if key not in fields:
            raise invalid_model_text(f"tree {index} has no {key}")
    num_leaves, num_cat = (
        int(tree_numbers(fields, key, 1, np.int64, index)[0]) for key in ("num_leaves", "num_cat")
    )
    if num_leaves < 1 or num_cat < 0:
        raise invalid_model_text(
            f"tree {index} num_leaves={num_leaves} num_cat={num_cat}, expected >= 1, >= 0"
        )
    if fields.get("is_linear", "0") != "0":
        raise invalid_model_text(f"tree {index} is_linear={fields['is_linear']}, expected 0")
    leaf_value = tree_numbers(fields, "leaf_value", num_leaves, np.float64, index)
    if not np.isfinite(leaf_value).all():
        bad = leaf_value[~np.isfinite(leaf_value)][0]
        raise invalid_model_text(f"tree {index} leaf_value holds {bad}, expected finite numbers")
    if num_leaves == 1:  # LightGBM reads nothing else of a one-leaf tree
        none = np.zeros(0, dtype=np.int64)
        return ParsedTree(
            block, none, np.zeros(0), none, none, none, none, none, leaf_value,
            cat_threshold=np.zeros(0, dtype=np.uint32),
        )  # fmt: skip
    n_nodes = num_leaves - 1
    for key in ("split_feature", "threshold", "left_child", "right_child"):
        if key not in fields:
            raise invalid_model_text(f"tree {index} has no {key}")
    split_feature = tree_numbers(fields, "split_feature", n_nodes, np.int64, index)
    threshold = tree_numbers(fields, "threshold", n_nodes, np.float64, index)
    left_child = tree_numbers(fields, "left_child", n_nodes, np.int64, index)
    right_child = tree_numbers(fields, "right_child", n_nodes, np.int64, index)
    decision_type = (
        tree_numbers(fields, "decision_type", n_nodes, np.int64, index)
        if "decision_type" in fields
        else np.zeros(n_nodes, dtype=np.int64)
    )
    if split_feature.min() < 0 or split_feature.max() >= n_features:
        raise invalid_model_text(f"tree {index} split_feature outside [0, {n_features})")
    if decision_type.min() < 0 or decision_type.max() > 127:
        raise invalid_model_text(f"tree {index} decision_type outside [0, 127] (an int8 of flags)")
    # Every node but the root, and every leaf, must be some node's child exactly once:
    # then the walk from the root meets no cycle and stops at a leaf.
    children = np.concatenate((left_child, right_child))
    if not (
        np.array_equal(np.sort(children[children >= 0]), np.arange(1, n_nodes))
        and np.array_equal(np.sort(~children[children < 0]), np.arange(num_leaves))
    ):
        raise invalid_model_text(f"tree {index} children do not form a tree of {num_leaves} leaves")
    kind = _node_kinds(decision_type, threshold, num_cat)
    bitset_start = np.zeros(n_nodes, dtype=np.int64)
    bitset_words = np.zeros(n_nodes, dtype=np.int64)
    cat_threshold = np.zeros(0, dtype=np.int64)
    if num_cat > 0:
        for key in ("cat_boundaries", "cat_threshold"):
            if key not in fields:
                raise invalid_model_text(f"tree {index} has num_cat={num_cat} but no {key}")
        cat_boundaries = tree_numbers(fields, "cat_boundaries", num_cat + 1, np.int64, index)
        if cat_boundaries[0] != 0 or np.any(np.diff(cat_boundaries) < 0):
            raise invalid_model_text(f"tree {index} cat_boundaries not rising from 0")
        cat_threshold = tree_numbers(
            fields, "cat_threshold", int(cat_boundaries[-1]), np.int64, index
        )
        if cat_threshold.size and (cat_threshold.min() < 0 or cat_threshold.max() >= 2**32):
            raise invalid_model_text(f"tree {index} cat_threshold outside the uint32 range")
        categorical = kind == CATEGORICAL
        sets = threshold[categorical]  # a categorical node's threshold is its bitset's index
        if np.any((sets != np.floor(sets)) | (sets < 0) | (sets >= num_cat)):
            raise invalid_model_text(
                f"tree {index} categorical threshold outside [0, num_cat={num_cat})"
            )
        sets = sets.astype(np.int64)
        bitset_start[categorical] = cat_boundaries[sets]
        bitset_words[categorical] = cat_boundaries[sets + 1] - cat_boundaries[sets]
    return ParsedTree(
        block, split_feature, threshold, kind, left_child, right_child,
        bitset_start, bitset_words, leaf_value, cat_threshold.astype(np.uint32),
    )  # fmt: skip



def parse_model(text: str) -> ParsedModel:
    """Every tree of a model text, parsed (:func:`split_model`, then :func:`parse_tree`)."""
    header, n_features, blocks = split_model(text)
    return ParsedModel(
        header, n_features, [parse_tree(k, block, n_features) for k, block in enumerate(blocks)]
    )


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
        kind[(decision_type & CATEGORICAL) > 0] = CATEGORICAL
    return kind.astype(np.int64)


@numba.njit(cache=True)
def goes_left(value, kind, threshold, bitsets, bitset_start, bitset_words):
    """LightGBM's Tree::Decision for one feature value at a node of these fields."""
    if kind == CATEGORICAL:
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
