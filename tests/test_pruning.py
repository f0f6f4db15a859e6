"""Reduced-error pruning of LightGBM trees, checked against LightGBM itself.

Every pruned tree is loaded by LightGBM and by the Forest, and its predictions are
compared with an expectation built independently of the pruner: each leaf of the pruned
tree is followed, split by split, through the original tree, where it must end at the
original leaf (whose value it keeps) or at an original node (whose ``internal_value`` it
takes) that LightGBM's own ``pred_leaf`` routes the same examples under.
"""

from __future__ import annotations

import itertools

import lightgbm as lgb
import numpy as np
import pytest

from agents.trees.forest import Forest
from agents.trees.model_text import parse_tree, split_model
from agents.trees.pruning import (
    _leaves_of_rows,
    _pairwise_sum,
    backfit_model_text,
    prune_model_text,
)

EFFECTS = np.array([0.0, 2.0, -1.0, 3.0])  # an action's effect on the label
# The effects where x0 <= 0 and where x0 > 0. They do not cancel over the two sides: with
# at most max_cat_to_onehot (4) categories, a LightGBM tree whose root the action cannot
# split never splits on the action below it either (measured: effects E and 4 - E gave a
# 63-leaf tree without one action split).
SIDE_EFFECTS = (4.0 - 0.5 * EFFECTS, EFFECTS)


def fit(inputs, labels, categorical=(), **overrides) -> str:
    """The model text of one boosting round, as the potential fits one."""
    params = {
        "objective": "regression",
        "learning_rate": 0.3,
        "boost_from_average": False,
        "num_leaves": 63,
        "min_data_in_leaf": 10,
        "min_sum_hessian_in_leaf": 0.0,
        "lambda_l2": 0.0,
        "num_threads": 1,
        "deterministic": True,
        "force_row_wise": True,
        "seed": 0,
        "verbosity": -1,
        **overrides,
    }
    dataset = lgb.Dataset(
        inputs, labels, categorical_feature=list(categorical), params={"verbosity": -1}
    )
    return lgb.train(params, dataset, num_boost_round=1).model_to_string()


def action_data(rng, n, noise=0.3):
    """States (x0 ~ N(0, 1), x1 ~ N(0, 1)) and an action in 0..3: the label is the action's
    effect on the side of x0's sign, plus noise."""
    states = rng.normal(size=(n, 2))
    actions = rng.integers(0, len(EFFECTS), n)
    labels = np.where(states[:, 0] > 0, SIDE_EFFECTS[1][actions], SIDE_EFFECTS[0][actions])
    labels += noise * rng.normal(size=n)
    return np.column_stack((states, actions)), labels


class Tree:
    """The test's own reading of a one-tree model text."""

    def __init__(self, text: str):
        self.text = text
        block = text[text.index("Tree=0\n") + 7 : text.index("end of trees")]
        self.fields = {
            key: value.split()
            for key, value in (line.split("=", 1) for line in block.strip().splitlines())
        }
        self.n_leaves = int(self.fields["num_leaves"][0])
        self.children = (
            [int(child) for child in self.fields["left_child"]],
            [int(child) for child in self.fields["right_child"]],
        )
        self.leaf_value = np.array(self.fields["leaf_value"], dtype=np.float64)
        self.internal_value = np.array(self.fields["internal_value"], dtype=np.float64)
        self.shrinkage = float(self.fields["shrinkage"][0])
        self.root = 0 if self.n_leaves > 1 else ~0

    def split(self, node: int) -> tuple:
        """What decides at ``node``: the feature, the decision type, the threshold or, for a
        categorical node, the words of its bitset."""
        decision = int(self.fields["decision_type"][node])
        threshold = self.fields["threshold"][node]
        if decision & 1 and int(self.fields["num_cat"][0]) > 0:
            bounds = [int(word) for word in self.fields["cat_boundaries"]]
            index = int(float(threshold))
            threshold = tuple(self.fields["cat_threshold"][bounds[index] : bounds[index + 1]])
        return self.fields["split_feature"][node], decision, threshold

    def leaves_under(self, reference: int) -> list[int]:
        if reference < 0:
            return [~reference]
        return [leaf for side in self.children for leaf in self.leaves_under(side[reference])]

    def paths(self) -> dict[int, list[tuple[int, int]]]:
        """Each leaf's path from the root: the nodes passed and the side taken (0 left)."""
        paths, stack = {}, [(self.root, [])]
        while stack:
            reference, path = stack.pop()
            if reference < 0:
                paths[~reference] = path
                continue
            for side in (0, 1):
                stack.append((self.children[side][reference], [*path, (reference, side)]))
        return paths

    def internal_nodes(self) -> range:
        return range(self.n_leaves - 1)

    def nodes_under(self, reference: int) -> list[int]:
        if reference < 0:
            return []
        below = [node for side in self.children for node in self.nodes_under(side[reference])]
        return [reference, *below]

    def categorical_nodes(self) -> list[int]:
        return [
            node for node in self.internal_nodes() if int(self.fields["decision_type"][node]) & 1
        ]

    def category_index(self, node: int) -> int:
        return int(float(self.fields["threshold"][node]))

    def booster(self) -> lgb.Booster:
        return lgb.Booster(model_str=self.text)

    def leaves(self, inputs: np.ndarray) -> np.ndarray:
        return self.booster().predict(inputs, pred_leaf=True).astype(np.int64).reshape(-1)

    def predict(self, inputs: np.ndarray) -> np.ndarray:
        return self.booster().predict(inputs, raw_score=True)

    def squared_error(self, inputs: np.ndarray, labels: np.ndarray) -> float:
        """The error of the tree's outputs η·h against η·labels, the pruner's scale."""
        return float(np.sum((self.shrinkage * labels - self.predict(inputs)) ** 2))


def expected_outputs(original: Tree, pruned: Tree, inputs: np.ndarray) -> np.ndarray:
    """What the pruned tree must give each row (module docstring), checking on the way that
    its splits are the original's and that LightGBM routes each row to a consistent place."""
    original_leaf, pruned_leaf = original.leaves(inputs), pruned.leaves(inputs)
    expected = np.full(len(inputs), np.nan)
    for leaf, path in pruned.paths().items():
        reference = original.root
        for node, side in path:
            assert reference >= 0, "the pruned tree splits below an original leaf"
            assert pruned.split(node) == original.split(reference)
            reference = original.children[side][reference]
        rows = pruned_leaf == leaf
        assert np.all(np.isin(original_leaf[rows], original.leaves_under(reference)))
        if reference < 0:
            value = original.leaf_value[~reference]
        else:
            value = original.internal_value[reference]
        assert pruned.leaf_value[leaf] == value
        expected[rows] = value
    return expected


def assert_predicts_pruned_paths(original: Tree, pruned_text: str, inputs: np.ndarray) -> Tree:
    pruned = Tree(pruned_text)
    expected = expected_outputs(original, pruned, inputs)
    np.testing.assert_array_equal(pruned.predict(inputs), expected)
    forest = Forest()
    forest.append(pruned_text)
    np.testing.assert_array_equal(forest.predict(inputs), expected)
    return pruned


def assert_reduced_error_fixed_point(pruned: Tree, inputs: np.ndarray, labels: np.ndarray):
    """Making any remaining internal node a leaf would increase the pruning set's error."""
    leaf = pruned.leaves(inputs)
    residual = pruned.shrinkage * labels - pruned.predict(inputs)
    for node in pruned.internal_nodes():
        reached = np.isin(leaf, pruned.leaves_under(node))
        as_leaf = pruned.shrinkage * labels[reached] - pruned.internal_value[node]
        assert np.sum(as_leaf**2) > np.sum(residual[reached] ** 2), f"node {node} prunable"


def test_routing_matches_lightgbm_leaves_with_missing_values_and_categories():
    rng = np.random.default_rng(0)
    states = rng.normal(size=(2000, 2))
    states[rng.random(2000) < 0.2, 0] = np.nan
    states[rng.random(2000) < 0.3, 1] = 0.0
    actions = rng.integers(0, 4, 2000)
    inputs = np.column_stack((states, actions))
    labels = EFFECTS[actions] + np.isnan(states[:, 0]) - 2.0 * (states[:, 1] == 0.0)
    labels += rng.normal(size=2000)
    probes = rng.normal(size=(3000, 3))
    probes[:, 2] = rng.choice([0.0, 1.0, 2.0, 3.0, 3.9, 4.0, 40.0, -1.0, np.nan, 1e-40], 3000)
    probes[rng.random(3000) < 0.2, 0] = np.nan
    zeros = rng.random(3000) < 0.2
    probes[zeros, 1] = rng.choice([0.0, -1e-36, 1e-36, np.nan], zeros.sum())
    missing_types, categorical = set(), False
    for zero_as_missing in (False, True):
        text = fit(inputs, labels, [2], zero_as_missing=zero_as_missing)
        _, n_features, blocks = split_model(text)
        tree = parse_tree(0, blocks[0], n_features)
        decisions = np.array(Tree(text).fields["decision_type"], dtype=np.int64)
        missing_types |= set((decisions >> 2) & 3)
        categorical |= bool(np.any(decisions & 1))
        for rows in (inputs, probes):
            leaves = _leaves_of_rows(
                rows, tree.split_feature, tree.threshold, tree.kind, tree.left_child,
                tree.right_child, tree.cat_threshold, tree.bitset_start, tree.bitset_words,
            )  # fmt: skip
            np.testing.assert_array_equal(leaves, Tree(text).leaves(rows))
    assert missing_types >= {1, 2} and categorical  # the types Zero and NaN, categories


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pruned_tree_loads_predicts_its_paths_and_is_a_reduced_error_fixed_point(seed):
    rng = np.random.default_rng(seed)
    inputs, labels = action_data(rng, 2400, noise=2.0)
    inputs[rng.random(2400) < 0.1, 1] = np.nan
    original = Tree(fit(inputs[:1600], labels[:1600], [2], min_data_in_leaf=5))
    pruning_inputs, pruning_labels = inputs[1600:], labels[1600:]
    pruned_text = prune_model_text(original.text, pruning_inputs, pruning_labels)
    probes = np.vstack((pruning_inputs, action_data(rng, 1000)[0]))
    pruned = assert_predicts_pruned_paths(original, pruned_text, probes)
    assert 1 < pruned.n_leaves < original.n_leaves  # a real pruning, not a trivial one
    assert pruned.squared_error(pruning_inputs, pruning_labels) <= original.squared_error(
        pruning_inputs, pruning_labels
    )
    assert_reduced_error_fixed_point(pruned, pruning_inputs, pruning_labels)


def prunings(tree: Tree, reference: int, leaf: np.ndarray, targets: np.ndarray) -> list:
    """Every pruning of the subtree at ``reference``, as (error on the targets, leaves)."""
    rows = np.isin(leaf, tree.leaves_under(reference))
    value = tree.leaf_value[~reference] if reference < 0 else tree.internal_value[reference]
    as_leaf = (float(np.sum((targets[rows] - value) ** 2)), 1)
    if reference < 0:
        return [as_leaf]
    left, right = (prunings(tree, side[reference], leaf, targets) for side in tree.children)
    return [as_leaf] + [(el + er, nl + nr) for el, nl in left for er, nr in right]


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_the_pruned_tree_is_the_smallest_of_least_error(seed):
    """Reduced-error pruning gives the pruning of least error on the pruning set and, of
    those, the smallest (Esposito, Malerba & Semeraro 1997), found here by enumeration."""
    rng = np.random.default_rng(10 + seed)
    inputs, labels = action_data(rng, 900, noise=3.0)
    original = Tree(fit(inputs[:600], labels[:600], [2], num_leaves=10))
    pruning_inputs, pruning_labels = inputs[600:], labels[600:]
    targets = original.shrinkage * pruning_labels
    every = prunings(original, original.root, original.leaves(pruning_inputs), targets)
    least = min(error for error, _ in every)
    smallest = min(size for error, size in every if error <= least * (1 + 1e-12))
    pruned = Tree(prune_model_text(original.text, pruning_inputs, pruning_labels))
    assert pruned.squared_error(pruning_inputs, pruning_labels) == pytest.approx(least, rel=1e-12)
    assert pruned.n_leaves == smallest
    assert 1 < smallest < original.n_leaves  # neither the whole tree nor a stump


def test_the_compiled_errors_are_numpys_sums_bit_for_bit():
    """The pruner sums a node's squared errors as ``np.sum`` does, so the trees it prunes,
    near-ties included, are those its earlier numpy version pruned (and the committed
    ``authors`` results still reproduce)."""
    rng = np.random.default_rng(12)
    sizes = [*range(0, 300), *rng.integers(300, 100_000, 40)]
    for n in sizes:
        values = rng.random(int(n)) ** 2 * 10.0 ** rng.uniform(-6, 6)
        padded = np.concatenate((rng.random(5), values, rng.random(3)))
        assert _pairwise_sum(padded, 5, len(values)) == np.sum(values), n


def test_pruning_the_last_splits_gives_the_tree_lightgbm_grows_with_fewer_leaves():
    """LightGBM grows best first, so its tree of 5 leaves is the first 4 splits of its tree
    of 9; pruning the other 4 away must number and write the tree as LightGBM does."""
    rng = np.random.default_rng(9)
    inputs, labels = action_data(rng, 1500, noise=1.0)
    large = Tree(fit(inputs, labels, [2], num_leaves=9))
    small = Tree(fit(inputs, labels, [2], num_leaves=5))
    assert small.categorical_nodes() and large.categorical_nodes()
    # The small tree's outputs as pruning labels: the large tree's first splits fit them
    # exactly, its last ones do not help.
    pruned = Tree(prune_model_text(large.text, inputs, small.predict(inputs) / large.shrinkage))
    for key, values in small.fields.items():
        if key in ("leaf_value", "leaf_weight"):  # a pruned node's value has six digits
            rtol = 5e-6 if key == "leaf_value" else 1e-12
            np.testing.assert_allclose(
                np.array(pruned.fields[key], float), np.array(values, float), rtol=rtol
            )
        else:
            assert pruned.fields[key] == values, key


def test_a_node_whose_value_fits_the_pruning_labels_is_the_only_one_pruned():
    rng = np.random.default_rng(3)
    inputs, labels = action_data(rng, 1500)
    original = Tree(fit(inputs, labels, [2]))
    node = next(node for node in original.internal_nodes() if node > 0)
    # Pruning labels that the node's value fits exactly below it and the leaves elsewhere.
    leaf = original.leaves(inputs)
    under = np.isin(leaf, original.leaves_under(node))
    targets = np.where(under, original.internal_value[node], original.leaf_value[leaf])
    pruned_text = prune_model_text(original.text, inputs, targets / original.shrinkage)
    pruned = assert_predicts_pruned_paths(original, pruned_text, inputs)
    removed = len(original.leaves_under(node)) - 1
    assert pruned.n_leaves == original.n_leaves - removed
    np.testing.assert_array_equal(pruned.predict(inputs)[under], original.internal_value[node])


def test_unreached_nodes_are_pruned_and_an_empty_set_leaves_lightgbms_one_leaf_tree():
    rng = np.random.default_rng(4)
    inputs, labels = action_data(rng, 1500)
    original = Tree(fit(inputs, labels, [2]))
    leaf = original.leaves(inputs)
    left = np.isin(leaf, original.leaves_under(original.children[0][0]))
    exact = original.leaf_value[leaf] / original.shrinkage  # no reached split is prunable
    pruned = Tree(prune_model_text(original.text, inputs[left], exact[left]))
    right = original.children[1][0]
    assert right >= 0 and pruned.children[1][0] < 0  # the unreached right subtree: a leaf
    assert pruned.leaf_value[~pruned.children[1][0]] == original.internal_value[right]
    assert pruned.n_leaves == len(original.leaves_under(original.children[0][0])) + 1

    stump = Tree(prune_model_text(original.text, inputs[:0], labels[:0]))
    one_leaf = Tree(fit(inputs, labels, [2], min_data_in_leaf=len(inputs)))
    assert list(stump.fields) == list(one_leaf.fields)
    assert {key for key, value in stump.fields.items() if not value} == {
        key for key, value in one_leaf.fields.items() if not value
    }
    assert stump.n_leaves == 1 and stump.leaf_value[0] == original.internal_value[0]
    np.testing.assert_array_equal(stump.predict(inputs), original.internal_value[0])


def test_internal_value_is_stored_shrunk_with_six_significant_digits():
    rng = np.random.default_rng(5)
    inputs = rng.normal(size=(1000, 2))
    labels = 2.0 + inputs[:, 0] + rng.normal(size=1000)
    original = Tree(fit(inputs, labels, learning_rate=0.3))
    root = original.internal_value[0]
    assert root == pytest.approx(0.3 * labels.mean(), rel=5e-6)  # shrunk, to six digits
    assert root == float(f"{root:.6g}")
    assert any(value != float(f"{value:.6g}") for value in original.leaf_value)  # 17 digits
    stump = Tree(prune_model_text(original.text, inputs[:0], labels[:0]))
    assert stump.leaf_value[0] == root


def test_pure_noise_prunes_to_about_one_leaf():
    sizes = []
    for seed in range(5):
        rng = np.random.default_rng(seed)
        inputs = np.column_stack((rng.normal(size=(1500, 2)), rng.integers(0, 4, 1500)))
        labels = rng.normal(size=1500)
        original = Tree(fit(inputs[:1000], labels[:1000], [2]))
        assert original.n_leaves > 30  # the unpruned tree fits the noise
        sizes.append(Tree(prune_model_text(original.text, inputs[1000:], labels[1000:])).n_leaves)
    assert max(sizes) <= 3 and sizes.count(1) >= 3, sizes


def test_a_clean_step_function_keeps_its_steps():
    rng = np.random.default_rng(6)

    def steps(n):
        inputs = np.column_stack((rng.uniform(0, 1, n), rng.normal(size=n)))
        return inputs, np.floor(4 * inputs[:, 0]) + 2.0 * (inputs[:, 1] > 0)

    inputs, labels = steps(2000)
    original = Tree(fit(inputs, labels, num_leaves=31, min_data_in_leaf=5, learning_rate=1.0))
    pruned = Tree(prune_model_text(original.text, *steps(600)))
    test_inputs, test_labels = steps(4000)
    assert pruned.n_leaves >= 8  # four steps of x0 times the sign of x1
    error = np.mean((pruned.predict(test_inputs) - test_labels) ** 2)
    assert error < 0.01 * np.var(test_labels)
    assert error <= np.mean((original.predict(test_inputs) - test_labels) ** 2) + 1e-3


def test_categorical_splits_survive_with_their_bitsets_renumbered():
    rng = np.random.default_rng(7)
    inputs, labels = action_data(rng, 3000)
    original = Tree(fit(inputs, labels, [2]))
    assert original.split(0)[0] == "0"  # the sign of x0 first, then the actions on each side
    assert len(original.categorical_nodes()) >= 2
    renumbered = False
    for side in (0, 1):
        pruning_inputs, pruning_labels = action_data(rng, 800)
        keep = (pruning_inputs[:, 0] > float(original.fields["threshold"][0])) == bool(side)
        pruned_text = prune_model_text(original.text, pruning_inputs[keep], pruning_labels[keep])
        unseen = np.column_stack((rng.normal(size=(400, 2)), np.arange(400) % 6 - 1.0))
        pruned = assert_predicts_pruned_paths(
            original, pruned_text, np.vstack((pruning_inputs, unseen))
        )
        kept = pruned.categorical_nodes()
        assert len(kept) == int(pruned.fields["num_cat"][0]) >= 1
        assert sorted(pruned.category_index(node) for node in kept) == list(range(len(kept)))
        # The kept bitsets come from this side (the other is one leaf); when its first
        # bitset was not the tree's first, they were renumbered, and the paths agree.
        reached = original.nodes_under(original.children[side][0])
        first = min(
            original.category_index(n) for n in original.categorical_nodes() if n in reached
        )
        renumbered |= first > 0
        # On the reached side the pruned tree tells apart the actions the original does,
        # in the order of their effects.
        rows = np.column_stack((np.full(4, 1.0 if side else -1.0), np.zeros(4), np.arange(4.0)))
        outputs, effects = pruned.predict(rows), SIDE_EFFECTS[side]
        assert len(set(outputs)) == len(set(original.predict(rows))) >= 2
        for a, b in itertools.combinations(range(4), 2):
            assert outputs[a] == outputs[b] or (outputs[a] < outputs[b]) == (
                effects[a] < effects[b]
            )
    assert renumbered


def test_bad_input_is_a_one_line_value_error():
    rng = np.random.default_rng(8)
    inputs, labels = action_data(rng, 500)
    text = fit(inputs, labels, [2])
    two_trees = lgb.train(
        {"objective": "regression", "num_threads": 1, "deterministic": True, "seed": 0,
         "verbosity": -1},
        lgb.Dataset(inputs, labels, params={"verbosity": -1}),
        num_boost_round=2,
    ).model_to_string()  # fmt: skip
    no_internal_value = "\n".join(
        line for line in text.split("\n") if not line.startswith("internal_value=")
    )
    unknown_field = text.replace("is_linear=0", "is_linear=0\nleaf_depth=1 2", 1)
    cases = [
        ("not a model", inputs, labels, "invalid LightGBM model text"),
        (two_trees, inputs, labels, "2 trees, expected 1"),
        (no_internal_value, inputs, labels, "no internal_value"),
        (unknown_field, inputs, labels, "'leaf_depth' unknown"),
        (text, inputs[:, :2], labels, r"inputs of shape \(500, 2\): expected \(n, 3\)"),
        (text, inputs, labels[:-1], r"labels of shape \(499,\): expected \(500,\)"),
        (text, inputs, np.where(np.arange(500) == 7, np.nan, labels), r"labels\[7\]=nan"),
    ]
    for model_text, rows, targets, message in cases:
        with pytest.raises(ValueError, match=message) as raised:
            prune_model_text(model_text, rows, targets)
        assert "\n" not in str(raised.value)


def test_backfitting_refits_every_reached_leaf_on_all_the_examples():
    rng = np.random.default_rng(11)
    inputs = rng.uniform(0, 1, size=(600, 2))
    labels = np.where(inputs[:, 0] < 0.5, 1.0, -1.0) + rng.normal(scale=0.3, size=600)
    params = {
        "objective": "regression", "learning_rate": 0.4, "boost_from_average": False,
        "num_leaves": 8, "min_data_in_leaf": 20, "num_threads": 1, "deterministic": True,
        "seed": 0, "verbosity": -1,
    }
    booster = lgb.train(params, lgb.Dataset(inputs[:300], labels[:300]), num_boost_round=1)
    refitted = backfit_model_text(booster.model_to_string(), inputs, labels)
    leaves = booster.predict(inputs, pred_leaf=True).ravel()
    predictions = lgb.Booster(model_str=refitted).predict(inputs)
    for leaf in np.unique(leaves):
        # Each leaf now predicts 0.4 × the mean label of all 600 examples reaching it.
        assert np.allclose(predictions[leaves == leaf], 0.4 * labels[leaves == leaf].mean())
    assert Forest().append(refitted) == 1
