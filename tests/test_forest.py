"""The compiled forest against LightGBM's own predict, bit for bit.

Every forest is grown as the potential grows one: one ``lgb.train`` of one round per
tree, on states with a NaN-holding feature and a feature with exact zeros, followed by
the action as a categorical feature. The parameters change from tree to tree (leaf
size, depth, leaf count, ``zero_as_missing``) so that the forests hold every missing
type, categorical splits, and trees of one leaf; the tests assert that they do, so a
change of LightGBM's defaults cannot empty them of a case silently.
"""

from __future__ import annotations

import lightgbm as lgb
import numpy as np
import pytest

from agents.trees.forest import Forest
from agents.trees.model_text import ZERO_THRESHOLD, parse_model, split_model

SEEDS = (0, 1, 2, 3)
N_EXAMPLES = 1500


def tree_params(rng: np.random.Generator, seed: int, zero_as_missing: bool = False) -> dict:
    return {
        "objective": "regression",
        "boost_from_average": False,
        "learning_rate": float(rng.uniform(0.05, 1.0)),
        "min_data_in_leaf": int(rng.choice([1, 5, 20, 100, 400])),
        "max_depth": int(rng.choice([1, 3, 8, 100])),
        "num_leaves": int(rng.choice([2, 7, 31, 300])),
        "min_sum_hessian_in_leaf": 0.0,
        "zero_as_missing": zero_as_missing,
        "num_threads": 1,
        "deterministic": True,
        "force_row_wise": True,
        "seed": seed,
        "verbosity": -1,
    }


class Grown:
    """A forest grown tree by tree, with the one-tree boosters that grew it."""

    def __init__(self, seed: int, n_trees: int = 12):
        rng = np.random.default_rng(seed)
        self.n_state_features = int(rng.integers(2, 7))
        self.n_actions = int(rng.integers(3, 6))
        states = rng.normal(size=(N_EXAMPLES, self.n_state_features))
        states[rng.random(N_EXAMPLES) < 0.15, 0] = np.nan
        states[rng.random(N_EXAMPLES) < 0.3, 1] = 0.0
        actions = rng.integers(0, self.n_actions, N_EXAMPLES)
        inputs = np.column_stack((states, actions))
        self.forest = Forest()
        self.boosters = []
        for t in range(n_trees):
            # The missing values pull one way or the other: both default directions.
            missing = np.isnan(states[:, 0]) * rng.choice([-1.0, 1.0])
            zero = (states[:, 1] == 0.0) * rng.choice([-1.0, 1.0])
            labels = rng.normal(size=N_EXAMPLES) + 0.5 * actions * (states[:, 0] > 0)
            labels += missing + zero
            if t % 4 == 3:  # nearly constant labels: a split gains almost nothing
                labels = np.full(N_EXAMPLES, rng.normal()) + 1e-9 * rng.normal(size=N_EXAMPLES)
            dataset = lgb.Dataset(
                inputs,
                labels,
                categorical_feature=[self.n_state_features],
                params={"verbosity": -1},
            )
            # zero_as_missing gives the missing type Zero, else NaN (feature 0) or None.
            params = tree_params(rng, seed * 1000 + t, zero_as_missing=t % 3 == 1)
            if t == 5:  # no leaf can hold fewer than all examples: a one-leaf tree
                params["min_data_in_leaf"] = N_EXAMPLES
            booster = lgb.train(params, dataset, num_boost_round=1)
            self.forest.append(booster.model_to_string())
            self.boosters.append(booster)
        self.rng = rng

    def merged(self) -> lgb.Booster:
        return lgb.Booster(model_str=self.forest.model_string())

    def thresholds(self, feature: int) -> np.ndarray:
        """The numerical thresholds of the trees on ``feature``, read from the model text."""
        fields = {}
        found = []
        for line in self.forest.model_string().splitlines():
            key, _, value = line.partition("=")
            fields[key] = value.split()
            if key == "decision_type" and fields["split_feature"]:
                features = np.array(fields["split_feature"], dtype=np.int64)
                numerical = np.array(fields["decision_type"], dtype=np.int64) & 1 == 0
                thresholds = np.array(fields["threshold"], dtype=np.float64)
                found.append(thresholds[(features == feature) & numerical])
        return np.concatenate(found)

    def fresh_states(self, n: int) -> np.ndarray:
        """States beyond the training range, on and next to thresholds, and edge values."""
        rng = self.rng
        states = 3.0 * rng.normal(size=(n, self.n_state_features))
        edges = np.array([
            np.nan, 0.0, -0.0, ZERO_THRESHOLD, -ZERO_THRESHOLD, 1e-40, -1e-40,
            np.inf, -np.inf, 1e300, -1e300,
        ])  # fmt: skip
        for feature in range(self.n_state_features):
            on = self.thresholds(feature)
            values = np.concatenate(
                (edges, on, np.nextafter(on, np.inf), np.nextafter(on, -np.inf))
            )
            pick = rng.random(n) < 0.6
            states[pick, feature] = rng.choice(values, size=int(pick.sum()))
        return states

    def fresh_rows(self, n: int) -> np.ndarray:
        """Rows whose action is mostly valid, else a category no tree has seen or can read."""
        odd = np.array([
            self.n_actions, 31, 32, 33, 64, 1e10, 2.0**31, -1.0, -0.5, 0.5, 2.9999,
            np.nan, np.inf, -np.inf, ZERO_THRESHOLD, -ZERO_THRESHOLD,
        ])  # fmt: skip
        actions = self.rng.integers(0, self.n_actions, n).astype(np.float64)
        pick = self.rng.random(n) < 0.3
        actions[pick] = self.rng.choice(odd, size=int(pick.sum()))
        return np.column_stack((self.fresh_states(n), actions))


def lightgbm_raw(booster: lgb.Booster, rows: np.ndarray, since: int, until: int) -> np.ndarray:
    return booster.predict(
        rows, raw_score=True, start_iteration=since, num_iteration=until - since, num_threads=1
    )


def action_rows(states: np.ndarray, n_actions: int) -> np.ndarray:
    return np.column_stack(
        (np.repeat(states, n_actions, axis=0), np.tile(np.arange(n_actions), len(states)))
    )


@pytest.fixture(scope="module", params=SEEDS)
def grown(request) -> Grown:
    return Grown(request.param)


def test_forests_hold_every_case(grown):
    trees = grown.merged().dump_model()["tree_info"]
    assert any(tree["num_leaves"] == 1 for tree in trees)
    text = grown.forest.model_string()
    decision_types = set()
    for line in text.splitlines():
        if line.startswith("decision_type="):
            decision_types |= {int(flag) for flag in line.split("=")[1].split()}
    assert any(flags & 1 for flags in decision_types)  # a categorical split
    numerical = {((flags >> 2) & 3, flags & 2) for flags in decision_types if not flags & 1}
    assert 0 in {missing_type for missing_type, _ in numerical}  # None: NaN is read as 0
    # Zero and NaN, each with missing values going left (2) and right (0).
    assert numerical >= {(1, 0), (1, 2), (2, 0), (2, 2)}


def test_equals_lightgbm_while_growing(grown):
    rows = grown.fresh_rows(400)
    forest = Forest()
    for t, booster in enumerate(grown.boosters, start=1):
        forest.append(booster.model_to_string())
        merged = lgb.Booster(model_str=forest.model_string())
        for since in (0, t // 2, t - 1):
            assert np.array_equal(
                forest.predict(rows, since, t), lightgbm_raw(merged, rows, since, t)
            )


def test_equals_lightgbm_on_every_range(grown):
    rows = grown.fresh_rows(1000)
    merged = grown.merged()
    n = grown.forest.n_trees
    for since in range(n):
        for until in range(since + 1, n + 1):
            ours = grown.forest.predict(rows, since, until)
            assert np.array_equal(ours, lightgbm_raw(merged, rows, since, until)), (since, until)


def test_actions_equal_lightgbm_on_the_repeated_rows(grown):
    states = grown.fresh_states(300)
    rows = action_rows(states, grown.n_actions)
    merged = grown.merged()
    n = grown.forest.n_trees
    for since, until in ((0, n), (0, 1), (n - 1, n), (2, 9), (5, 6)):
        ours = grown.forest.predict_actions(states, grown.n_actions, since, until)
        theirs = lightgbm_raw(merged, rows, since, until).reshape(len(states), grown.n_actions)
        assert ours.shape == (len(states), grown.n_actions)
        assert np.array_equal(ours, theirs), (since, until)


def test_sum_is_the_one_tree_boosters_added_in_order(grown):
    """The merged text the forest writes predicts what the boosters it came from sum to."""
    rows = grown.fresh_rows(500)
    total = np.zeros(len(rows))
    for booster in grown.boosters:
        total += booster.predict(rows, raw_score=True, num_threads=1)
    assert np.array_equal(lightgbm_raw(grown.merged(), rows, 0, len(grown.boosters)), total)
    assert np.array_equal(grown.forest.predict(rows), total)


def test_model_text_round_trip(grown):
    text = grown.forest.model_string()
    reloaded = Forest()
    assert reloaded.append(text) == grown.forest.n_trees
    assert reloaded.model_string() == text
    # LightGBM's own writing of the loaded model (with tree_sizes and parameters).
    rewritten = Forest()
    rewritten.append(grown.merged().model_to_string())
    rows = grown.fresh_rows(500)
    assert np.array_equal(reloaded.predict(rows), grown.forest.predict(rows))
    assert np.array_equal(rewritten.predict(rows), grown.forest.predict(rows))


def test_multi_round_booster_appends_all_its_trees():
    rng = np.random.default_rng(7)
    inputs = np.column_stack((rng.normal(size=(800, 3)), rng.integers(0, 4, 800)))
    dataset = lgb.Dataset(
        inputs, rng.normal(size=800), categorical_feature=[3], params={"verbosity": -1}
    )
    booster = lgb.train(
        tree_params(rng, 7) | {"min_data_in_leaf": 10, "num_leaves": 15}, dataset, num_boost_round=6
    )
    forest = Forest()
    forest.append(booster.model_to_string())
    forest.append(booster.model_to_string())
    assert forest.n_trees == 12
    rows = np.column_stack((3 * rng.normal(size=(500, 3)), rng.integers(0, 4, 500)))
    once = booster.predict(rows, raw_score=True, num_threads=1)
    assert np.array_equal(forest.predict(rows, 0, 6), once)
    assert np.array_equal(forest.predict(rows, 6), once)
    assert np.array_equal(forest.predict(rows, 2, 5), lightgbm_raw(booster, rows, 2, 5))


def dumped_tree(node: dict, leaves: dict, nodes: dict) -> int:
    """Walk LightGBM's JSON dump of a tree from ``node``, filling ``leaves`` (index:
    value) and ``nodes`` (index: feature, left, right); the node's index as the model
    text numbers it (~leaf for a leaf)."""
    if "split_index" not in node:  # a leaf (a one-leaf tree's has no leaf_index)
        leaves[node.get("leaf_index", 0)] = node["leaf_value"]
        return ~node.get("leaf_index", 0)
    nodes[node["split_index"]] = (
        node["split_feature"],
        dumped_tree(node["left_child"], leaves, nodes),
        dumped_tree(node["right_child"], leaves, nodes),
    )
    return node["split_index"]


def test_the_public_parser_reads_what_lightgbm_dumps(grown):
    """parse_model's trees are LightGBM's own (its JSON dump of the same model): the
    leaves, each node's feature and children, and the header's feature count."""
    text = grown.merged().model_to_string()
    model = parse_model(text)
    dump = grown.merged().dump_model()
    assert model.n_features == dump["max_feature_idx"] + 1 == grown.n_state_features + 1
    assert [tree.text for tree in model.trees] == split_model(text).blocks
    assert len(model.trees) == len(dump["tree_info"]) == grown.forest.n_trees
    for tree, info in zip(model.trees, dump["tree_info"], strict=True):
        leaves, nodes = {}, {}
        dumped_tree(info["tree_structure"], leaves, nodes)
        assert tree.leaf_value.tolist() == [leaves[k] for k in range(len(leaves))]
        assert [tuple(map(int, n)) for n in zip(
            tree.split_feature, tree.left_child, tree.right_child, strict=True
        )] == [nodes[k] for k in range(len(nodes))]


def one_split_text(threshold: float, decision_type: int) -> str:
    """A LightGBM one-split tree on feature 0 with the given threshold and decision type."""
    rng = np.random.default_rng(3)
    inputs = rng.normal(size=(200, 2))
    labels = np.where(inputs[:, 0] > 0.0, 1.0, -1.0)
    params = tree_params(rng, 3) | {"num_leaves": 2, "min_data_in_leaf": 5}
    text = lgb.train(params, lgb.Dataset(inputs, labels), num_boost_round=1).model_to_string()
    lines = text.splitlines()
    [at] = [k for k, line in enumerate(lines) if line.startswith("threshold=")]
    lines[at] = f"threshold={threshold!r}"
    [at] = [k for k, line in enumerate(lines) if line.startswith("decision_type=")]
    lines[at] = f"decision_type={decision_type}"
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("decision_type", [0, 2, 4, 6, 8, 10])
@pytest.mark.parametrize("threshold", [1e-37, -1e-37, ZERO_THRESHOLD, -ZERO_THRESHOLD, 0.0])
def test_values_below_the_zero_threshold_reach_the_tree_as_zero(threshold, decision_type):
    """Thresholds inside LightGBM's zero band separate tiny inputs only if they are kept."""
    text = one_split_text(threshold, decision_type)
    forest = Forest()
    forest.append(text)
    tiny = np.array([
        0.0, -0.0, 1e-36, -1e-36, 1e-38, -1e-38, ZERO_THRESHOLD, -ZERO_THRESHOLD,
        np.nextafter(ZERO_THRESHOLD, 1.0), -np.nextafter(ZERO_THRESHOLD, 1.0), np.nan,
    ])  # fmt: skip
    rows = np.column_stack((tiny, np.zeros_like(tiny)))
    theirs = lgb.Booster(model_str=text).predict(rows, raw_score=True, num_threads=1)
    assert np.array_equal(forest.predict(rows), theirs)
    assert len(set(theirs)) == 2  # both leaves reached: the inputs discriminate


@pytest.mark.parametrize("decision_type", [1, 3, 5, 7, 9, 11])
def test_a_categorical_flag_in_a_tree_without_categories_is_numerical(decision_type):
    """LightGBM walks a tree of num_cat=0 by numerical decisions, whatever its flags."""
    text = one_split_text(0.25, decision_type)
    assert field(text, "num_cat") == ["0"]
    forest = Forest()
    forest.append(text)
    values = np.array([-1.0, 0.0, 0.25, np.nextafter(0.25, 1.0), 1.0, 2.0, np.nan, 3.5])
    rows = np.column_stack((values, np.zeros_like(values)))
    theirs = lgb.Booster(model_str=text).predict(rows, raw_score=True, num_threads=1)
    assert np.array_equal(forest.predict(rows), theirs)
    assert len(set(theirs)) == 2


def test_empty_forest_and_empty_ranges_give_zeros(grown):
    forest = Forest()
    assert forest.model_string() == ""
    assert np.array_equal(forest.predict(np.ones((3, 4))), np.zeros(3))
    assert np.array_equal(forest.predict_actions(np.ones((3, 2)), 4), np.zeros((3, 4)))
    states = grown.fresh_states(5)
    n = grown.forest.n_trees
    a = grown.n_actions
    assert np.array_equal(grown.forest.predict_actions(states, a, n, n + 5), np.zeros((5, a)))
    assert np.array_equal(grown.forest.predict(action_rows(states, a), 4, 4), np.zeros(5 * a))
    full = grown.forest.predict_actions(states, a, 0, 10**9)
    assert np.array_equal(full, grown.forest.predict_actions(states, a))


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda f, n: f.predict(np.ones((2, n + 1))), r"features of shape \(2, \d+\)"),
        (lambda f, n: f.predict(np.ones(n)), r"features of shape \(\d+,\)"),
        (lambda f, n: f.predict_actions(np.ones((2, n)), 3), r"states of shape \(2, \d+\)"),
        (lambda f, n: f.predict_actions(np.ones((2, n - 1)), 0), r"n_actions=0"),
        (lambda f, n: f.predict(np.ones((2, n)), since=-1), r"since=-1"),
        (lambda f, n: f.predict(np.ones((2, n)), since=1.5), r"since=1.5"),
    ],
)
def test_bad_inputs_are_one_line_errors(grown, call, message):
    with pytest.raises(ValueError, match=message) as error:
        call(grown.forest, grown.n_state_features + 1)
    assert "\n" not in str(error.value)


def swap_line(text: str, prefix: str, replacement: str) -> str:
    lines = text.splitlines()
    at = next(k for k, line in enumerate(lines) if line.startswith(prefix))
    lines[at] = replacement
    return "\n".join(lines) + "\n"


def field(text: str, key: str) -> list[str]:
    """The values of the first field ``key`` of a model text."""
    line = next(line for line in text.splitlines() if line.startswith(key + "="))
    return line.split("=", 1)[1].split()


def swap_token(text: str, key: str, replacement: str, position: int = 0) -> str:
    """The text with one value of the first field ``key`` replaced."""
    values = field(text, key)
    values[position] = replacement
    return swap_line(text, key + "=", f"{key}=" + " ".join(values))


def spoil_category_set(text: str) -> str:
    """The first categorical node pointing past the tree's num_cat bitsets."""
    flags = [int(value) for value in field(text, "decision_type")]
    node = next(k for k, value in enumerate(flags) if value & 1)
    return swap_token(text, "threshold", field(text, "num_cat")[0], node)


MALFORMED = {
    "empty": (lambda text: "", "expected 'Tree=0'"),
    "no end": (lambda text: text[: text.index("end of trees")], "expected 'Tree=0'"),
    "not a model": (lambda text: "hello\nTree=0\nend of trees\n", "first line 'hello'"),
    "leaf count": (
        lambda text: swap_line(text, "leaf_value=", "leaf_value=1 2"),
        "2 leaf_value values",
    ),
    "bad number": (lambda text: swap_token(text, "threshold", "x"), "threshold=.*expected numbers"),
    "nan leaf": (
        lambda text: swap_token(text, "leaf_value", "nan", 2),
        r"tree 0 leaf_value holds nan, expected finite numbers",
    ),
    "infinite leaf": (
        lambda text: swap_token(text, "leaf_value", "-inf", 1),
        r"tree 0 leaf_value holds -inf, expected finite numbers",
    ),
    "cycle": (lambda text: swap_token(text, "left_child", "0"), "do not form a tree of 5 leaves"),
    "feature": (lambda text: swap_token(text, "split_feature", "3"), r"outside \[0, 3\)"),
    "category set": (spoil_category_set, r"categorical threshold outside \[0, num_cat=1\)"),
    "linear": (lambda text: swap_line(text, "is_linear=", "is_linear=1"), "is_linear=1"),
    "multiclass": (
        lambda text: swap_line(text, "num_tree_per_iteration=", "num_tree_per_iteration=3"),
        "num_tree_per_iteration=3",
    ),
    "averaged": (
        lambda text: text.replace("\nobjective=", "\naverage_output\nobjective="),
        "average_output",
    ),
    "tree index": (lambda text: text.replace("Tree=0\n", "Tree=4\n"), "'Tree=4'"),
    "no leaves": (lambda text: text.replace("num_leaves=", "leaves="), "has no num_leaves"),
    "features": (
        lambda text: swap_line(text, "max_feature_idx=", "max_feature_idx=40"),
        "max_feature_idx=40, expected",
    ),
}


def one_tree_text(leaves: int = 2) -> str:
    rng = np.random.default_rng(11)
    inputs = np.column_stack((rng.normal(size=(300, 2)), rng.integers(0, 3, 300)))
    params = tree_params(rng, 11) | {"num_leaves": leaves, "min_data_in_leaf": 5, "max_depth": 8}
    dataset = lgb.Dataset(
        inputs, rng.normal(size=300), categorical_feature=[2], params={"verbosity": -1}
    )
    return lgb.train(params, dataset, num_boost_round=1).model_to_string()


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_model_text_is_a_one_line_error_that_changes_nothing(case):
    spoil, message = MALFORMED[case]
    forest = Forest()
    forest.append(one_tree_text(leaves=6))
    before = forest.model_string()
    rows = np.column_stack((np.linspace(-2, 2, 50), np.linspace(2, -2, 50), np.arange(50) % 3))
    scores = forest.predict(rows)
    with pytest.raises(ValueError, match=message) as error:
        forest.append(spoil(one_tree_text(leaves=5)))
    assert "\n" not in str(error.value)
    assert str(error.value).startswith("invalid LightGBM model text")
    assert forest.n_trees == 1
    assert forest.model_string() == before
    assert np.array_equal(forest.predict(rows), scores)


def test_a_bad_tree_in_a_multi_tree_text_adds_none_of_them(grown):
    text = grown.forest.model_string()
    last = text.rindex("leaf_value=")
    end = text.index("\n", last)
    values = text[last + len("leaf_value=") : end].split()
    spoiled = text[:last] + "leaf_value=" + " ".join(["oops", *values[1:]]) + text[end:]
    forest = Forest()
    with pytest.raises(ValueError, match=f"tree {grown.forest.n_trees - 1} leaf_value='oops"):
        forest.append(spoiled)
    assert forest.n_trees == 0
    assert forest.model_string() == ""


def test_model_text_must_be_a_string():
    with pytest.raises(ValueError, match="of type bytes: expected str"):
        Forest().append(one_tree_text().encode())
