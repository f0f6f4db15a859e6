"""Action features: each action's block of state columns prepended to the tree rows
(``agents.trees.potential``, ``agents.tree_policy``), and Ms. Pac-Man's declaration of them."""

import json

import gymnasium as gym
import lightgbm as lgb
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import agents
import pb_envs
from agents.trees.potential import TreePotential, action_feature_columns
from pb_envs.pacman.observations import ACTION_FEATURES

BLOCKS = [[0, 1], [2, 3], []]


def potential(**settings) -> TreePotential:
    columns = action_feature_columns(BLOCKS, n_actions=3, state_width=5)
    return TreePotential(3, initial_value=1.0, action_columns=columns, **settings)


def test_rows_are_the_action_block_then_the_state_then_the_action():
    state = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    rows = potential().features(np.tile(state, (3, 1)), np.array([0, 1, 2]))
    np.testing.assert_array_equal(rows[0], [0.1, 0.2, *state, 0.0])
    np.testing.assert_array_equal(rows[1], [0.3, 0.4, *state, 1.0])
    assert np.isnan(rows[2, :2]).all()
    np.testing.assert_array_equal(rows[2, 2:], [*state, 2.0])


def test_psi_equals_lightgbm_predict_of_the_materialised_rows():
    rng = np.random.default_rng(3)
    psi = potential(min_leaf_fraction=0.01)
    for tree in range(6):
        states = rng.random((400, 5))
        actions = rng.integers(0, 3, 400)
        psi.fit_tree(states, actions, rng.normal(size=400), step_size=0.5, seed=tree)
    # Repeated states and enough trees take the once-per-distinct-state path too.
    states = np.repeat(rng.random((300, 5)), 3, axis=0)
    rows = psi.features(np.repeat(states, 3, axis=0), np.tile(np.arange(3), len(states)))
    booster = lgb.Booster(model_str=psi.model_string())
    expected = 1.0 + booster.predict(rows, raw_score=True).reshape(len(states), 3)
    np.testing.assert_array_equal(psi.values(states), expected)
    later = booster.predict(rows, raw_score=True, start_iteration=2, num_iteration=4)
    np.testing.assert_array_equal(psi.increment(states, since=2), later.reshape(-1, 3))


def test_one_split_on_a_shared_block_feature_fits_a_rule_about_every_action():
    """The label is +1 where the action's own first block column is below 0.5: one split
    (depth 1) on the block fits it exactly; on the plain rows it cannot."""
    rng = np.random.default_rng(0)
    states = rng.random((3000, 5))
    actions = rng.integers(0, 2, 3000)
    own = states[np.arange(3000), 2 * actions]
    labels = np.where(own < 0.5, 1.0, -1.0)
    blocks = action_feature_columns([[0], [2]], n_actions=2, state_width=5)
    with_blocks = TreePotential(2, 0.0, action_columns=blocks, max_depth=1,
                                min_leaf_fraction=0.001)
    plain = TreePotential(2, 0.0, max_depth=1, min_leaf_fraction=0.001)
    for psi in (with_blocks, plain):
        psi.fit_tree(states, actions, labels, step_size=1.0, seed=0)
    fitted = with_blocks.values(states)[np.arange(3000), actions]
    np.testing.assert_array_equal(np.sign(fitted), labels)
    plain_fitted = plain.values(states)[np.arange(3000), actions]
    assert np.mean(np.sign(plain_fitted) == labels) < 0.8


def test_pacman_names_its_action_features_only_for_the_features_observation():
    single = gym.make(pb_envs.PACMAN_ID)
    vector = gym.make_vec(pb_envs.PACMAN_ID, num_envs=2, obs_type="features")
    assert single.unwrapped.metadata["action_features"] == ACTION_FEATURES
    assert vector.metadata["action_features"] == ACTION_FEATURES
    assert ACTION_FEATURES[1] == [5, 6, 7, 8, 9, 22]  # RIGHT: its block and heading bit
    assert ACTION_FEATURES[4] == []  # NEUTRAL
    grid = gym.make_vec(pb_envs.PACMAN_ID, num_envs=2, obs_type="grid")
    assert "action_features" not in grid.metadata
    vector.metadata["action_features"][0].append(99)  # a copy per env
    assert ACTION_FEATURES[0] == [0, 1, 2, 3, 4, 21]


@pytest.mark.slow
def test_a_learner_reads_the_env_blocks_and_saves_them(tmp_path):
    env = gym.make_vec(pb_envs.PACMAN_ID, num_envs=4, decision="junction",
                       autoreset_mode=AutoresetMode.DISABLED)
    learner = agents.make("policyboost", action_features="env", n_trajectories=4)
    learner.learn(env, 3, seed=0)
    np.testing.assert_array_equal(
        learner.potential.action_columns[:4], np.array(ACTION_FEATURES[:4])
    )
    assert (learner.potential.action_columns[4] == -1).all()
    assert learner.get_params()["action_features"] == "env"
    assert learner.potential.n_trees > 0
    path = tmp_path / "learner.json"
    learner.save(path)
    loaded = agents.load(path)
    observations = np.random.default_rng(1).random((9, 25))
    np.testing.assert_array_equal(
        loaded.behaviour_probabilities(observations),
        learner.behaviour_probabilities(observations),
    )


def test_a_learner_file_with_bad_action_columns_is_refused(tmp_path):
    env = gym.make_vec(pb_envs.PACMAN_ID, num_envs=2, decision="junction",
                       autoreset_mode=AutoresetMode.DISABLED)
    learner = agents.make("policyboost", action_features="env", n_trajectories=2)
    learner.learn(env, 1, seed=0)
    path = tmp_path / "learner.json"
    learner.save(path)
    document = json.loads(path.read_text())
    document["state"]["action_columns"][1][0] = 25  # past the 25 features
    path.write_text(json.dumps(document))
    with pytest.raises(ValueError, match=r"action_columns .* column indices in \[-1, 25\)"):
        agents.load(path)


@pytest.mark.parametrize("learner", ["policyboost", "nppg"])
@pytest.mark.parametrize(
    "value, message",
    [
        (3, "invalid action_features 3: expected None, 'env' or a list"),
        ("auto", "invalid action_features 'auto'"),
        ([[0.5]], "invalid action_features [[0.5]]"),
    ],
)
def test_malformed_action_features_are_refused_at_construction(learner, value, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
        agents.make(learner, action_features=value)


@pytest.mark.parametrize(
    "value, message",
    [
        ("env", "the env names no action features"),
        ([[0]], "expected a list of 2 lists of column indices"),
        ([[0], [0, 1]], "expected the non-empty blocks to have one length"),
        ([[], []], "expected the non-empty blocks to have one length"),
        ([[0], [2]], r"column 2 of action 1: expected an int in \[0, 1\)"),
    ],
)
def test_action_features_that_do_not_fit_the_env_are_refused_when_learning_starts(
    value, message
):
    env = gym.make_vec("CorridorWorld-PB-v0", num_envs=2)
    learner = agents.make("policyboost", action_features=value, n_trajectories=2)
    with pytest.raises(ValueError, match=message):
        learner.learn(env, 1, seed=0)
    assert learner.potential is None and learner.observation_shape is None


def test_an_env_naming_malformed_action_features_is_refused():
    env = gym.make_vec("CorridorWorld-PB-v0", num_envs=2)
    env.metadata = {**env.metadata, "action_features": [[0], 1]}
    learner = agents.make("policyboost", action_features="env", n_trajectories=2)
    with pytest.raises(ValueError, match="expected a list of 2 lists of column indices"):
        learner.learn(env, 1, seed=0)
