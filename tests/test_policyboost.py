"""PolicyBoost's parts: labels, pools, the potential, persistence, bad input."""

import math
import re

import lightgbm as lgb
import numpy as np
import pytest

import agents
import pb_envs  # noqa: F401  (registers the env ids)
from agents.nppg import NPPG
from agents.policies import GibbsFamily
from agents.policyboost import PolicyBoost, centralised_labels, ranking_labels
from agents.pools import BestPool, ReservoirPool
from agents.trees.potential import DEDUPLICATE_FROM, TreePotential, VectorTreePotential, unique_rows
from pb_core.trajectory import Trajectory


def _gibbs_terms(probs, epsilon=0.0, n_actions=2):
    """log p^π(τ) and ∂ log β/∂Ψ per step from the steps' π(a_t|s_t) (Eq. 3)."""
    family = GibbsFamily(epsilon)
    log_p = np.array([np.log(family.behaviour_of(p, n_actions)).sum() for p in probs])
    return log_p, [family.log_gradient_of(p, n_actions) for p in probs]


def test_centralised_labels_plain_mean_by_hand():
    rewards = np.array([0.5, -1.0])
    probs = [np.array([0.5, 0.25]), np.array([0.8])]
    labels = centralised_labels(rewards, *_gibbs_terms(probs), baseline="mean")
    # R̄ = -0.25, M = 2, label = (R - R̄)/M · (1 - π) when ε = 0.
    assert np.allclose(labels[0], [0.375 * 0.5, 0.375 * 0.75], rtol=0, atol=1e-15)
    assert np.allclose(labels[1], [-0.375 * 0.2], rtol=0, atol=1e-15)


def test_centralised_labels_importance_weighted_by_hand():
    rewards = np.array([0.5, -1.0])
    probs = [np.array([0.5, 0.25]), np.array([0.8])]
    labels = centralised_labels(rewards, *_gibbs_terms(probs), baseline="importance")
    # p(τ0) = 0.125, p(τ1) = 0.8: weights 8 and 1.25, normalised.
    mean = (8 * 0.5 + 1.25 * -1.0) / 9.25
    assert np.allclose(labels[0], [(0.5 - mean) / 2 * 0.5, (0.5 - mean) / 2 * 0.75], atol=1e-15)
    assert np.allclose(labels[1], [(-1.0 - mean) / 2 * 0.2], atol=1e-15)


def test_centralised_labels_account_for_epsilon_greedy_behaviour():
    rewards = np.array([1.0, 0.0])
    probs = [np.array([0.6]), np.array([0.1])]
    labels = centralised_labels(rewards, *_gibbs_terms(probs, 0.3, 3), baseline="mean")
    for reward, p, label in ((1.0, 0.6, labels[0][0]), (0.0, 0.1, labels[1][0])):
        behaviour = 0.7 * p + 0.1
        assert label == pytest.approx((reward - 0.5) / 2 * 0.7 * p * (1 - p) / behaviour, abs=1e-15)


def test_ranking_labels_by_hand():
    rewards = np.array([-0.2, -1.0, 0.4])
    log_p = np.array([-50.0, -900.0, -20.0])
    behaviour = [np.array([0.5, 0.9]), np.array([0.3]), np.array([0.7, 0.2, 0.6])]
    step_rewards = [np.array([-1.0, 1.0]), np.array([-1.0]), np.array([-1.0, -1.0, 1.0])]
    labels = ranking_labels(rewards, log_p, behaviour, step_rewards)
    scaled = log_p / 1000
    for i in range(3):
        weights = [math.exp(-(scaled[i] - scaled[j]) * (rewards[i] - rewards[j])) for j in range(3)]
        total = sum(weights)
        reward_term = total * rewards[i] - sum(w * r for w, r in zip(weights, rewards, strict=True))
        likelihood_term = total * scaled[i] - sum(
            w * s for w, s in zip(weights, scaled, strict=True)
        )
        for t, (p, r) in enumerate(zip(behaviour[i], step_rewards[i], strict=True)):
            expected = (reward_term / p + likelihood_term * r) * p * (1 - p)
            assert labels[i][t] == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_ranking_labels_take_step_rewards_in_units_of_the_largest():
    """Points (Ms. Pac-Man) give the labels of the same rewards in units of the largest;
    rewards of ±1 (the classic domains) are their own unit, the authors' labels."""
    rewards = np.array([0.3, 0.1])
    log_p = np.array([-40.0, -70.0])
    behaviour = [np.array([0.5, 0.9]), np.array([0.3])]
    points = [np.array([10.0, 200.0]), np.array([50.0])]
    in_units = [p / 200.0 for p in points]
    assert all(
        np.array_equal(a, b)
        for a, b in zip(ranking_labels(rewards, log_p, behaviour, points),
                        ranking_labels(rewards, log_p, behaviour, in_units), strict=True)
    )
    unit_rewards = [np.array([-1.0, 1.0]), np.array([-1.0])]
    scaled = log_p / 1000
    weights = np.exp(-np.subtract.outer(scaled, scaled) * np.subtract.outer(rewards, rewards))
    likelihood = weights.sum(axis=1) * scaled - weights @ scaled
    reward_term = weights.sum(axis=1) * rewards - weights @ rewards
    labels = ranking_labels(rewards, log_p, behaviour, unit_rewards)
    expected = (reward_term[0] / 0.9 + likelihood[0] * 1.0) * 0.9 * 0.1
    assert labels[0][1] == pytest.approx(expected, rel=1e-13)


def _pooled(reward_sum, actions, reached):
    """A training-set sample of a trajectory ending with ``reward_sum`` (horizon 10)."""
    from agents.policyboost import _Sample

    n = len(actions)
    rewards = np.full(n, -1.0)
    rewards[-1] = reward_sum
    traj = Trajectory(
        states=np.zeros((n, 1)), actions=np.array(actions), behaviour_probs=np.full(n, 0.5),
        rewards=rewards, terminated=reached, truncated=not reached, goal_reached=reached,
        horizon=10,
    )
    return _Sample(traj, None, 0)


def test_learner_scales_labels_by_their_largest_magnitude():
    learner = PolicyBoost(objective="centralised")
    learner._discrete_policy(2)
    sample = _pooled
    labels = learner._labels([sample(0.0, [0, 1], True), sample(-1.0, [1, 1, 0], False)])
    assert np.abs(labels).max() == pytest.approx(1.0)
    # Ψ0 is uniform, so every label is the trajectory's (R - R̄) up to the common scale.
    assert labels[0] == labels[1] > 0 > labels[2] == labels[3] == labels[4]


def test_running_max_scaling_keeps_later_labels_relative_to_the_largest_so_far():
    learner = PolicyBoost(objective="centralised", label_scaling="running_max")
    learner._discrete_policy(2)
    learner._label_unit = 0.0
    wide = learner._labels([_pooled(0.0, [0, 1], True), _pooled(-1.0, [1, 1, 0], False)])
    assert np.abs(wide).max() == pytest.approx(1.0)
    # Two trajectories that agree more: R(τ) differ by 0.09 against 0.2 before, so the
    # labels are 0.45 of the run's unit (max_abs would blow them back up to 1).
    close = learner._labels([_pooled(0.0, [0, 1], True), _pooled(-0.1, [1, 1], True)])
    unscaled = PolicyBoost(objective="centralised", label_scaling="none")
    unscaled._discrete_policy(2)
    raw_wide = unscaled._labels([_pooled(0.0, [0, 1], True), _pooled(-1.0, [1, 1, 0], False)])
    raw_close = unscaled._labels([_pooled(0.0, [0, 1], True), _pooled(-0.1, [1, 1], True)])
    assert np.allclose(close, raw_close / np.abs(raw_wide).max(), rtol=1e-12)
    assert np.abs(close).max() == pytest.approx(0.45)


def test_best_pool_keeps_the_top_and_incumbents_win_ties():
    pool = BestPool(3, score=lambda item: item[0])
    pool.update([(5, "a"), (1, "b"), (3, "c")])
    pool.update([(3, "d"), (4, "e"), (0, "f")])
    assert pool.items == [(5, "a"), (4, "e"), (3, "c")]
    pool.update([(9, "g")])
    assert [s for s, _ in pool.items] == [9, 5, 4]


def test_reservoir_pool_is_a_uniform_sample():
    capacity, offered, repeats = 5, 40, 4000
    counts = np.zeros(offered)
    rng = np.random.default_rng(0)
    for _ in range(repeats):
        pool = ReservoirPool(capacity, rng)
        for item in range(offered):  # offered one batch at a time, as line 8 does
            pool.update([item])
        assert len(pool.items) == capacity and len(set(pool.items)) == capacity
        counts[pool.items] += 1
    expected = repeats * capacity / offered
    chi_square = float(((counts - expected) ** 2 / expected).sum())
    # 39 degrees of freedom: the 99.9% quantile of χ² is about 72.1.
    assert chi_square < 72.1
    assert pool.seen == offered


def test_merged_potential_equals_the_sum_of_its_trees():
    rng = np.random.default_rng(1)
    states = rng.uniform(-1, 1, size=(600, 2))
    actions = rng.integers(0, 3, size=600)
    potential = TreePotential(3, initial_value=1.0, max_depth=100, min_leaf_fraction=0.01)
    trees = []
    for k in range(4):
        labels = np.sin((k + 1) * states[:, 0]) * (actions - 1) + states[:, 1] ** 2
        text = potential.fit_tree(states, actions, labels, step_size=0.7, seed=k)
        trees.append(lgb.Booster(model_str=text))
    query = rng.uniform(-1.5, 1.5, size=(50, 2))
    rows = potential.features(np.repeat(query, 3, axis=0), np.tile(np.arange(3), 50))
    expected = 1.0 + sum(tree.predict(rows, raw_score=True) for tree in trees).reshape(50, 3)
    assert potential.n_trees == 4
    assert np.allclose(potential.values(query), expected, rtol=0, atol=1e-12)
    increment = sum(tree.predict(rows, raw_score=True) for tree in trees[2:]).reshape(50, 3)
    assert np.allclose(potential.increment(query, since=2), increment, rtol=0, atol=1e-12)
    # The trees are real: they vary with the action and the state.
    assert np.ptp(expected) > 0.5


def test_merged_potential_is_bit_identical_to_lightgbm_and_round_trips():
    rng = np.random.default_rng(4)
    states = rng.uniform(-1, 1, size=(800, 3))
    actions = rng.integers(0, 4, size=800)
    potential = TreePotential(4, initial_value=0.0, min_leaf_fraction=0.02)
    for k in range(5):
        labels = np.cos((k + 1) * states[:, 0]) * (actions - 1.5) + states[:, 2]
        potential.fit_tree(states, actions, labels, step_size=0.3, seed=k)
    query = rng.uniform(-2, 2, size=(40, 3))
    rows = potential.features(np.repeat(query, 4, axis=0), np.tile(np.arange(4), 40))
    merged = lgb.Booster(model_str=potential.model_string())
    assert np.array_equal(
        potential.values(query), merged.predict(rows, raw_score=True).reshape(40, 4)
    )
    restored = TreePotential(4, initial_value=0.0)
    restored.load_model_string(potential.model_string())
    assert restored.n_trees == 5 and np.array_equal(restored.values(query), potential.values(query))


def test_repeated_states_are_evaluated_once_with_the_same_values():
    rng = np.random.default_rng(6)
    states = rng.uniform(-1, 1, size=(3000, 2))
    actions = rng.integers(0, 3, size=3000)
    potential = TreePotential(3, min_leaf_fraction=0.01)
    for k in range(40):
        potential.fit_tree(states, actions, np.sin(states[:, 0] * (k + 1)) * actions, 0.5, k)
    batch = np.repeat(rng.uniform(-1, 1, size=(5, 2)), 10, axis=0)  # 50 rows, 5 distinct
    assert DEDUPLICATE_FROM <= 40 * 50 * 3
    walked = potential._forest.predict_actions(batch, 3)
    assert np.array_equal(potential.increment(batch, since=0), walked)
    assert np.array_equal(potential.increment(batch, since=10, until=30),
                          potential._forest.predict_actions(batch, 3, 10, 30))


def test_distinct_rows_are_bytewise_in_first_occurrence_order():
    rng = np.random.default_rng(7)
    for n, d, distinct in ((50, 2, 5), (20_000, 3, 7_000), (1, 4, 1)):
        pool = rng.normal(size=(distinct, d))
        states = np.ascontiguousarray(pool[rng.integers(0, distinct, n)])
        unique, inverse = unique_rows(states)
        assert np.array_equal(unique[inverse], states)
        bytewise = np.unique(states.view(np.dtype((np.void, 8 * d))).ravel())
        assert len(unique) == len(bytewise)
        firsts = np.array([np.flatnonzero(inverse == k)[0] for k in range(min(len(unique), 50))])
        assert np.all(np.diff(firsts) > 0)  # numbered in the order they first occur
    # Bytewise: -0.0 is not 0.0, and a NaN equals a NaN of the same bits.
    signed = np.array([[0.0, np.nan], [-0.0, np.nan], [0.0, np.nan]])
    unique, inverse = unique_rows(signed)
    assert len(unique) == 2 and inverse.tolist() == [0, 1, 0]


def test_a_fit_without_a_split_adds_step_size_times_the_mean_label():
    # Too few examples for two leaves: LightGBM stores the mean label unshrunk; Ψ gains
    # η times it, as a least-squares h_t without a split would give.
    potential = TreePotential(2, initial_value=1.0, min_leaf_fraction=0.6)
    states, actions = np.linspace(0, 1, 10)[:, None], np.tile([0, 1], 5)
    potential.fit_tree(states, actions, np.full(10, 0.5), step_size=0.1, seed=0)
    assert potential.n_trees == 1
    assert np.array_equal(potential.values(np.zeros((3, 1))), np.full((3, 2), 1.0 + 0.1 * 0.5))


def test_a_vector_potential_fits_one_forest_per_dimension():
    rng = np.random.default_rng(2)
    states = rng.uniform(-1, 1, size=(2000, 2))
    targets = np.column_stack((states[:, 0] > 0, -1.0 * (states[:, 1] > 0.5))).astype(float)
    potential = VectorTreePotential(2, min_leaf_fraction=0.01)
    potential.fit_tree(states, targets, step_size=0.5, seed=0)
    potential.fit_tree(states, targets, step_size=0.5, seed=1)
    assert potential.n_trees == 2
    probe = np.array([[0.5, 0.9], [-0.5, 0.0]])
    # Two half steps towards a step function the trees represent exactly.
    assert np.allclose(potential.values(probe), [[1.0, -1.0], [0.0, 0.0]], atol=1e-12)
    assert np.allclose(potential.increment(probe, since=1), [[0.5, -0.5], [0.0, 0.0]])
    restored = VectorTreePotential(2)
    restored.load_model_strings(potential.model_strings())
    assert np.array_equal(restored.values(probe), potential.values(probe))
    with pytest.raises(ValueError, match="invalid potential: 1 models, expected 2"):
        restored.load_model_strings(potential.model_strings()[:1])


def test_all_zero_labels_store_no_tree():
    potential = TreePotential(2)
    states, actions = np.zeros((10, 1)), np.zeros(10, dtype=np.int64)
    assert potential.fit_tree(states, actions, np.zeros(10), step_size=1.0, seed=0) is None
    assert potential.n_trees == 0
    assert np.array_equal(potential.values(np.ones((3, 1))), np.ones((3, 2)))


def test_tree_depth_binds_not_the_leaf_cap():
    rng = np.random.default_rng(2)
    states = rng.uniform(0, 1, size=(4000, 1))
    actions = np.zeros(4000, dtype=np.int64)
    labels = rng.normal(size=4000)
    shallow = TreePotential(1, max_depth=3, min_leaf_fraction=1e-9)
    shallow_tree = lgb.Booster(model_str=shallow.fit_tree(states, actions, labels, 1.0, seed=0))
    deep = TreePotential(1, max_depth=100, min_leaf_fraction=1e-9)
    tree = lgb.Booster(model_str=deep.fit_tree(states, actions, labels, 1.0, seed=0))
    assert shallow_tree.dump_model()["tree_info"][0]["num_leaves"] == 8
    # Noise labels with 1-example leaves: a depth-100 tree splits down to LightGBM's
    # resolution, one leaf per feature bin, far past what a leaf cap of 2^3 would allow.
    assert tree.dump_model()["tree_info"][0]["num_leaves"] >= 250


def test_trajectory_reward_holds_the_goal_for_the_rest_of_the_horizon():
    reached = Trajectory(
        np.zeros((3, 1)), np.zeros(3, dtype=int), np.ones(3), np.array([-1.0, -1.0, 1.0]),
        terminated=True, truncated=False, goal_reached=True, horizon=10,
    )
    assert reached.trajectory_reward == pytest.approx((-1 - 1 + 1 + 1 * 7) / 10)
    unfinished = Trajectory(
        np.zeros((10, 1)), np.zeros(10, dtype=int), np.ones(10), -np.ones(10),
        terminated=False, truncated=True, goal_reached=False, horizon=10,
    )
    assert unfinished.trajectory_reward == -1.0


def test_save_load_round_trip_gives_identical_probabilities(tmp_path):
    learner = agents.make("policyboost", n_trajectories=10, epsilon=0.1)
    learner.learn("CorridorWorld-PB-v0", iterations=4, seed=0)
    assert learner.potential.n_trees == 4
    path = tmp_path / "policy.json"
    learner.save(path)
    loaded = agents.load(path)
    assert isinstance(loaded, PolicyBoost) and loaded.get_params() == learner.get_params()
    probe = np.random.default_rng(0).uniform(-2, 12, size=(500, 1))
    assert np.array_equal(
        loaded.behaviour_probabilities(probe), learner.behaviour_probabilities(probe)
    )
    assert np.array_equal(loaded.act(probe, True, np.random.default_rng(0)),
                          learner.act(probe, True, np.random.default_rng(0)))
    assert not list(tmp_path.glob(".*tmp"))


def test_learning_is_reproducible_under_a_seed():
    histories = [
        PolicyBoost(n_trajectories=8).learn("CorridorWorld-PB-v0", iterations=3, seed=11)
        for _ in range(2)
    ]
    def steps(history):
        return [(r.env_steps, r.mean_steps, r.mean_return) for r in history]

    assert steps(histories[0]) == steps(histories[1])
    other = PolicyBoost(n_trajectories=8).learn("CorridorWorld-PB-v0", iterations=3, seed=12)
    assert steps(other) != steps(histories[0])


def test_demonstrations_enter_pool_best_and_shape_the_first_tree():
    demo_states = np.linspace(4.0, 0.2, 20)[:, None]
    demo = Trajectory(
        demo_states, np.zeros(20, dtype=np.int64), np.ones(20),
        np.r_[-np.ones(19), 0.0], terminated=True, truncated=False, goal_reached=True,
        horizon=200,
    )
    learner = PolicyBoost(n_trajectories=5, demonstrations=[demo])
    learner.learn("CorridorWorld-PB-v0", iterations=1, seed=0)
    # The demonstration walks left from x = 4 and scores far above random walks:
    # after one tree the policy prefers "left" where the demonstration went.
    probs = learner.behaviour_probabilities(np.array([[2.0], [3.0]]))
    assert np.all(probs[:, 0] > 0.5)


def test_a_demonstration_trains_with_the_current_policy_probabilities():
    """A person's recorded probability is 1; under the ranking objective it would zero the
    demonstration's labels (p_t(1 - p_t)), so a demonstration's p_t is π(a_t|s_t) now."""
    from agents.policyboost import _Sample

    learner = PolicyBoost()
    learner._discrete_policy(2)
    learner._label_unit = 0.0
    demo, sampled = _pooled(0.0, [0, 0], True), _pooled(-1.0, [1, 1, 0], False)
    human = Trajectory(
        demo.trajectory.states, demo.trajectory.actions, np.ones(2), demo.trajectory.rewards,
        terminated=True, truncated=False, goal_reached=True, horizon=10,
    )
    as_demo = learner._labels([_Sample(human, None, 0, demonstration=True), sampled])
    # Ψ0 is uniform, so π = 0.5: the same labels as a sampled trajectory that stored 0.5.
    as_sample = learner._labels([demo, sampled])
    assert np.abs(as_demo[:2]).min() > 0
    assert np.array_equal(as_demo, as_sample)
    as_sampled_human = learner._labels([_Sample(human, None, 0), sampled])
    assert np.all(as_sampled_human[:2] == 0)


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"step_size": -1.0}, "invalid step_size -1.0"),
        ({"n_trajectories": 0}, "invalid n_trajectories 0"),
        ({"epsilon": 1.5}, "invalid epsilon 1.5"),
        ({"objective": "fancy"},
         "invalid objective 'fancy': expected one of 'centralised', 'ranking'"),
        ({"baseline": "median"}, "invalid baseline 'median'"),
        ({"pool_best": -1}, "invalid pool_best -1"),
    ],
)
def test_bad_hyperparameters_are_clear_errors(params, message):
    with pytest.raises(ValueError, match=message):
        PolicyBoost(**params)


def test_unknown_learner_and_bad_seed_and_unknown_env_are_clear_errors():
    with pytest.raises(ValueError, match=r"unknown learner 'boost': expected one of .*policyboost"):
        agents.make("boost")
    with pytest.raises(ValueError, match="invalid seed '1': expected a non-negative int"):
        PolicyBoost().learn("CorridorWorld-PB-v0", iterations=1, seed="1")
    with pytest.raises(ValueError, match="unknown env id 'Corridor-v9'"):
        PolicyBoost().learn("Corridor-v9", iterations=1, seed=0)
    with pytest.raises(RuntimeError, match="no policy yet"):
        PolicyBoost().act(np.zeros((1, 1)))


def test_observations_of_the_wrong_shape_are_a_clear_error_not_lightgbms():
    learner = agents.make("policyboost", n_trajectories=5)
    learner.learn("MountainCar-PB-v0", 2, seed=0)
    message = (r"^invalid observations of shape \(4, 3\): expected \(n, 2\), a batch of the "
               r"observations the learner was trained on$")
    for call in (learner.act, learner.behaviour_probabilities):
        with pytest.raises(ValueError, match=message):
            call(np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"invalid observations of shape \(2,\)"):
        learner.act(np.zeros(2))


def test_an_env_id_in_gymnasiums_module_form_imports_the_module():
    history = agents.make("policyboost", n_trajectories=3).learn(
        "pb_envs:CorridorWorld-PB-v0", 1, seed=0
    )
    assert len(history) == 1
    with pytest.raises(ValueError, match=r"import pb_envs first, or pass 'pb_envs:Pong-v5'"):
        agents.make("policyboost").learn("Pong-v5", 1, seed=0)


def test_loading_a_malformed_file_is_a_clear_error(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text("{not json")
    with pytest.raises(ValueError, match=r"invalid learner file .*not JSON"):
        agents.load(path)
    path.write_text('{"learner": "policyboost"}')
    with pytest.raises(
        ValueError, match="expected the keys learner, params, observation_shape, state"
    ):
        agents.load(path)


def test_the_named_configurations_are_what_the_paper_and_the_authors_ran():
    from agents.configs import available, named_params

    assert {"paper", "authors"} <= set(available("policyboost"))
    # Algorithm 1 as written: Eq. 6 with its importance-weighted R̄_S, Gibbs draws, raw labels.
    assert named_params("policyboost", "paper") == {
        "objective": "centralised", "baseline": "importance", "label_scaling": "none",
        "sampling": "gibbs", "epsilon": 0.0, "step_size": 1.0, "min_leaf_fraction": 0.005,
        "prune_fraction": 0.0, "pool_best": 10, "pool_uniform": 10,
    }
    # The authors' code: ranking objective, greedy sampler, no exploration, max-abs labels,
    # trees pruned on a held-out third (WEKA's REPTree).
    authors = agents.make("policyboost", config="authors")
    assert (authors.objective, authors.sampling, authors.epsilon, authors.label_scaling) == (
        "ranking", "greedy", 0.0, "max_abs"
    )
    assert authors.min_leaf_fraction == 0.001
    assert authors.prune_fraction == pytest.approx(1 / 3)
    assert (authors.pool_best, authors.pool_uniform) == (10, 10)
    # The default keeps Pool_best and drops Pool_uniform (the study: class docstring).
    assert (PolicyBoost().pool_best, PolicyBoost().pool_uniform) == (10, 0)
    # The constructor's defaults are the default configuration.
    assert agents.make("policyboost", config="default").get_params() == PolicyBoost().get_params()
    # The default reading the env's action blocks (Ms. Pac-Man), nothing else changed.
    assert agents.make("policyboost", config="action_features").get_params() == {
        **PolicyBoost().get_params(), "action_features": "env",
    }
    # One configuration for every discrete domain (the paper's claim); of the helicopter's
    # continuous policy only the authors' has its own table: their continuous code filled
    # no pools (pinned here).
    for config in available("policyboost"):
        for env_id in ("CorridorWorld-PB-v0", "MountainCar-PB-v0", "Acrobot-PB-v0", "PacMan-PB-v0"):
            assert agents.make("policyboost", config=config).get_params() == agents.make(
                "policyboost", config=config, env_id=env_id
            ).get_params()
    helicopter = "HelicopterHover-PB-v0"
    assert named_params("policyboost", "authors", helicopter) == {
        **named_params("policyboost", "authors"), "pool_best": 0, "pool_uniform": 0,
    }
    assert named_params("policyboost", "paper", helicopter) == named_params("policyboost", "paper")


ENV_IDS = ("CorridorWorld-PB-v0", "MountainCar-PB-v0", "Acrobot-PB-v0", "HelicopterHover-PB-v0",
           "PacMan-PB-v0")


def test_one_default_configuration_serves_every_env_discrete_or_continuous():
    from agents.configs import configured_envs, named_params

    # No per-env table: the plain constructor, config="default" with or without an env id
    # (what pb-bench train builds) are one learner on every env.
    assert configured_envs("policyboost", "default") == ()
    for env_id in ENV_IDS:
        assert named_params("policyboost", "default", env_id) == named_params(
            "policyboost", "default")
        assert agents.make("policyboost", config="default", env_id=env_id).get_params() == (
            PolicyBoost().get_params())
    assert PolicyBoost().min_leaf_fraction == "auto"
    # "auto" resolves by the policy family when learn starts.
    leaves = {}
    for env_id in ("CorridorWorld-PB-v0", "HelicopterHover-PB-v0"):
        learner = PolicyBoost(n_trajectories=2)
        learner.learn(env_id, 1, seed=0)
        leaves[env_id] = (learner.continuous, learner.potential.min_leaf_fraction)
    assert leaves == {"CorridorWorld-PB-v0": (False, 0.002), "HelicopterHover-PB-v0": (True, 0.25)}
    assert PolicyBoost(min_leaf_fraction=0.01).min_leaf_fraction == 0.01
    with pytest.raises(ValueError, match="invalid min_leaf_fraction 'big': expected one of "
                                         "'auto' or a number > 0 and <= 1"):
        PolicyBoost(min_leaf_fraction="big")
    with pytest.raises(ValueError, match="invalid min_leaf_fraction 0: expected a number > 0"):
        PolicyBoost(min_leaf_fraction=0)


def test_a_pruned_potential_grows_smaller_trees_that_lightgbm_reads_the_same():
    rng = np.random.default_rng(8)
    states = rng.uniform(0, 10, size=(3000, 1))
    actions = rng.integers(0, 2, size=3000)
    labels = np.where(states[:, 0] < 5, 1.0, -1.0) * (2 * actions - 1) + rng.normal(size=3000)
    grown = TreePotential(2, min_leaf_fraction=0.002)
    pruned = TreePotential(2, min_leaf_fraction=0.002, prune_fraction=1 / 3)
    leaves = []
    for potential in (grown, pruned):
        tree = lgb.Booster(model_str=potential.fit_tree(states, actions, labels, 1.0, seed=3))
        leaves.append(tree.dump_model()["tree_info"][0]["num_leaves"])
    # Noise on a two-region signal: pruning on the held-out third cuts most leaves.
    assert leaves[1] < leaves[0] / 3
    query = np.linspace(0, 10, 41)[:, None]
    rows = pruned.features(np.repeat(query, 2, axis=0), np.tile([0, 1], 41))
    merged = lgb.Booster(model_str=pruned.model_string()).predict(rows, raw_score=True)
    assert np.array_equal(pruned.values(query), 1.0 + merged.reshape(41, 2))
    # The signal survives: right of 5 action 0 is preferred, left of it action 1.
    psi = pruned.values(np.array([[2.0], [8.0]]))
    assert psi[0, 1] > psi[0, 0] and psi[1, 0] > psi[1, 1]


@pytest.mark.parametrize(
    ("argument", "value", "message"),
    [("epsilon", 1.5, "invalid epsilon 1.5: expected a number >= 0.0 and <= 1.0"),
     ("sampling", "soft", "invalid sampling 'soft': expected one of 'gibbs', 'greedy'"),
     ("width", 0.0, "invalid width 0.0: expected a number > 0.0"),
     ("tree_depth", 0, "invalid tree_depth 0: expected an int >= 1"),
     ("min_leaf_fraction", 1.5, "invalid min_leaf_fraction 1.5: expected a number > 0.0 and "
      "<= 1.0"),
     ("prune_fraction", 0.95, "invalid prune_fraction 0.95: expected a number >= 0.0 and "
      "<= 0.9"),
     ("action_features", "all", "invalid action_features 'all': expected None, 'env' or a list"),
     ("num_threads", 0, "invalid num_threads 0: expected an int >= 1")],
)
def test_the_shared_tree_hyperparameters_are_checked_alike_for_both_tree_learners(
    argument, value, message
):
    """PolicyBoost and NPPG check the hyperparameters of their trees and Gibbs family
    with one function: the same one-line error for the same bad value."""
    for learner in (PolicyBoost, NPPG):
        with pytest.raises(ValueError, match=f"^{re.escape(message)}"):
            learner(**{argument: value})


def test_only_policyboost_resolves_min_leaf_fraction_auto():
    """"auto" is PolicyBoost's (the fraction by policy family); NPPG has no such table,
    so "auto" is refused as a value that is not a number."""
    assert PolicyBoost(min_leaf_fraction="auto").min_leaf_fraction == "auto"
    message = "invalid min_leaf_fraction 'auto': expected a number > 0.0 and <= 1.0"
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        NPPG(min_leaf_fraction="auto")
