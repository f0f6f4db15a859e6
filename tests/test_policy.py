"""A learner's policy on its own (``agents.policy``): saved and loaded, it acts bit for bit
as the learner does, for every learner and both kinds of actions; a learner file (the
committed leaderboard's ``.policy.json`` files) loads as its policy; a bad policy file is
one line naming the file and the field; the bench evaluates a loaded policy as it
evaluates the learner."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from file_edits import REMOVE, with_edit

import agents
import pb_envs
from agents.policy import Policy
from agents.trees.potential import TreePotential, VectorTreePotential
from pb_bench.running.evaluation import evaluate, learner_policy

CORRIDOR, HELICOPTER = "CorridorWorld-PB-v0", pb_envs.HELICOPTER_ID
RESULTS = Path(__file__).resolve().parent.parent / "leaderboard" / "results"

RUNS = {
    "policyboost": ("policyboost", {"n_trajectories": 5}, CORRIDOR),
    "policyboost-action-features": (
        "policyboost", {"n_trajectories": 5, "action_features": [[0], [0]]}, CORRIDOR),
    "policyboost-continuous": ("policyboost", {"n_trajectories": 3}, HELICOPTER),
    "nppg": ("nppg", {"n_trajectories": 5}, CORRIDOR),
    "nppg-continuous": ("nppg", {"n_trajectories": 3}, HELICOPTER),
    "reinforce": ("reinforce", {"n_trajectories": 5}, CORRIDOR),
    "reinforce-continuous": ("reinforce", {"n_trajectories": 3}, HELICOPTER),
    "sarsa": ("sarsa", {"n_trajectories": 2}, CORRIDOR),
    "sarsa-action-set": (
        "sarsa", {"order": 0, "n_trajectories": 1,
                  "action_set": [[0.0] * 4, [0.1] * 4, [-0.1, 0.0, 0.1, 0.0]]}, HELICOPTER, 1),
    "lspi": ("lspi", {"n_trajectories": 5}, CORRIDOR),
}
"""Every kind of policy: the 5 learners, discrete and continuous actions (the learner,
its hyperparameters, its env[, its iterations: 2 unless given])."""


@pytest.fixture(scope="module")
def trained():
    """name → a learner trained on its env (:data:`RUNS`)."""
    learners = {}
    for kind, (name, params, env_id, *iterations) in RUNS.items():
        learner = agents.make(name, **params)
        learner.learn(env_id, iterations[0] if iterations else 2, seed=0)
        learners[kind] = learner
    return learners


def probe(learner) -> np.ndarray:
    """Observations across the env's box, 64 of them, from a fixed generator."""
    rng = np.random.default_rng(3)
    low, high = (-1.0, 11.0) if learner.observation_shape == (1,) else (-2.0, 2.0)
    return rng.uniform(low, high, size=(64, *learner.observation_shape))


def assert_acts_alike(policy, reference, observations: np.ndarray) -> None:
    """Same preferences, probabilities, greedy actions and ties, and draws, bit for bit."""
    assert np.array_equal(policy.preferences.values(observations),
                          reference.preferences.values(observations))
    if isinstance(reference.family, agents.policies.DiscreteFamily):
        assert np.array_equal(policy.behaviour_probabilities(observations),
                              reference.behaviour_probabilities(observations))
    uniforms = np.random.default_rng(5).random(len(observations))
    for mine, theirs in zip(policy.greedy(observations, uniforms),
                            reference.greedy(observations, uniforms), strict=True):
        assert np.array_equal(mine, theirs)
    for deterministic in (False, True):
        assert np.array_equal(
            policy.act(observations, deterministic, rng=np.random.default_rng(9)),
            reference.act(observations, deterministic, rng=np.random.default_rng(9)),
        )


@pytest.mark.parametrize("kind", list(RUNS))
def test_a_saved_policy_loads_and_acts_bit_identically(trained, tmp_path, kind):
    learner = trained[kind]
    policy = learner.policy
    if isinstance(policy.preferences, TreePotential | VectorTreePotential):
        assert policy.preferences.n_trees > 0, "a policy of trees should have trees"
    path = tmp_path / f"{kind}.policy.json"
    policy.save(path)
    loaded = agents.load_policy(path)
    assert type(loaded) is Policy and loaded.learner == learner.name
    observations = probe(learner)
    assert_acts_alike(loaded, policy, observations)
    greedy = {"deterministic": True, "rng": np.random.default_rng(2)}
    assert np.array_equal(loaded.act(observations, **greedy),
                          learner.act(observations, deterministic=True,
                                      rng=np.random.default_rng(2)))
    # Without a generator, a loaded policy draws as a loaded learner does (seeded with 0).
    saved_learner = tmp_path / f"{kind}.json"
    learner.save(saved_learner)
    assert np.array_equal(Policy.load(path).act(observations),
                          agents.load(saved_learner).act(observations))
    # The file is the policy: saving the loaded policy writes the same document.
    assert loaded.document() == json.loads(path.read_text())


@pytest.mark.parametrize("kind", ["policyboost", "policyboost-continuous", "sarsa-action-set"])
def test_a_learner_file_loads_as_its_learners_policy(trained, tmp_path, kind):
    learner = trained[kind]
    path = tmp_path / f"{kind}.json"
    learner.save(path)
    policy = agents.load_policy(path)
    assert type(policy) is Policy and policy.learner == learner.name
    assert_acts_alike(policy, learner.policy, probe(learner))


@pytest.mark.parametrize("name", ["68381b833ca621aa", "db02ecc397045169", "4e3dc7564b781d57",
                                  "1f17ba53e313d380"])
def test_the_committed_leaderboard_policies_load_as_policies(tmp_path, name):
    """The kept learner files of the committed leaderboard (Sarsa(λ), REINFORCE, LSPI and
    PolicyBoost with action features on Corridor World) need no conversion, and a policy
    file written from one acts the same."""
    path = RESULTS / "fig4" / f"{name}.policy.json"
    policy = agents.load_policy(path)
    learner = agents.load(path)
    assert policy.learner == learner.name
    observations = probe(learner)
    assert_acts_alike(policy, learner.policy, observations)
    policy.save(tmp_path / "converted.json")
    assert_acts_alike(agents.load_policy(tmp_path / "converted.json"), policy, observations)


def test_a_loaded_policy_evaluates_as_its_learner(trained, tmp_path):
    """The bench's evaluation needs no learner: the loaded policy's is the learner's."""
    learner = trained["policyboost"]
    learner.policy.save(tmp_path / "pb.policy.json")
    loaded = agents.load_policy(tmp_path / "pb.policy.json")
    by_learner = evaluate(CORRIDOR, {}, 6, 1_000_000, learner_policy(learner))
    by_policy = evaluate(CORRIDOR, {}, 6, 1_000_000, learner_policy(loaded))
    assert by_policy == by_learner
    assert set(by_policy) == {"greedy", "stochastic"} and "tie_fraction" in by_policy["greedy"]


def test_learner_policy_is_a_view_that_acts_as_the_learner(trained):
    """``learner.act`` is its policy's; without a generator both draw from the learner's
    evaluation stream, one after the other."""
    learner = agents.make("reinforce", n_trajectories=3)
    learner.learn(CORRIDOR, 1, seed=4)
    twin = agents.make("reinforce", n_trajectories=3)
    twin.learn(CORRIDOR, 1, seed=4)
    observations = np.linspace(-1.0, 11.0, 50)[:, None]
    assert np.array_equal(np.concatenate([learner.act(observations),
                                          learner.policy.act(observations)]),
                          np.concatenate([twin.policy.act(observations),
                                          twin.act(observations)]))
    assert learner.policy.preferences.table is learner.preferences


# ----- bad policy files ----------------------------------------------------------


@pytest.fixture(scope="module")
def documents(trained, tmp_path_factory):
    """kind → the policy file's JSON object of every kind of policy."""
    folder = tmp_path_factory.mktemp("policies")
    saved = {}
    for kind, learner in trained.items():
        learner.policy.save(folder / f"{kind}.json")
        saved[kind] = json.loads((folder / f"{kind}.json").read_text())
    return saved


EDITS = {
    "policyboost": [
        ("policy_format_version", 2), ("policy_format_version", "1"),
        ("learner", REMOVE), ("learner", 3), ("observation_shape", [0]),
        ("observation_shape", [2], "preferences.model"), ("family", REMOVE), ("family", []),
        ("extra", 1),
        ("family.name", "softmax"), ("family.epsilon", 1.5), ("family.epsilon", REMOVE),
        ("family.sampling", "soft"), ("family.width", 0.1),
        ("preferences", REMOVE), ("preferences.kind", "linear_mean"),
        ("preferences.kind", REMOVE), ("preferences.initial_value", float("nan")),
        ("preferences.initial_value", "1"), ("preferences.n_actions", 3),
        ("preferences.n_actions", 0),
        ("preferences.action_columns", [[0], [0]], "preferences.model"),
        ("preferences.model", REMOVE), ("preferences.model", "not a model"),
        ("preferences.model", lambda m: m.replace("max_feature_idx=1", "max_feature_idx=2")),
        ("action_set", [[0.0]]),
    ],
    "policyboost-action-features": [
        ("preferences.action_columns", [[0], [1]]), ("preferences.action_columns", [[0]]),
        ("preferences.action_columns", None, "preferences.model"),
    ],
    "policyboost-continuous": [
        ("family.action_low", REMOVE),
        ("family.action_low", lambda low: low[:3], "family.action_high"),
        ("family.action_high", lambda high: [-5.0] * len(high)), ("family.width", 0.0),
        ("family.width", float("inf")), ("preferences.kind", "tree_potential"),
        ("preferences.models", lambda m: m[:3]), ("preferences.models", [5] * 4),
        ("action_set", [[0.0] * 4]),
    ],
    "reinforce": [
        ("preferences.bins", 0), ("preferences.bins", 11, "preferences.preferences"),
        ("preferences.low", [0.0, 0.0]),
        ("preferences.high", lambda high: [-5.0]),
        ("preferences.preferences", lambda p: p[:-1]), ("preferences.extra", 1),
    ],
    "reinforce-continuous": [
        ("preferences.weights", lambda w: [row[:-1] for row in w]),
        ("preferences.weights", lambda w: [[float("inf")] * len(row) for row in w]),
        ("preferences.weights", REMOVE),
    ],
    "sarsa": [
        ("family.name", "gibbs", "family.sampling"), ("preferences.q", REMOVE),
        ("preferences.q.order", -1),
        ("preferences.q.weights", lambda w: [row[:-1] for row in w]),
        ("preferences.q.low", [0.0, 0.0]),
    ],
    "sarsa-action-set": [
        ("action_set", lambda a: a[:2]), ("action_set", lambda a: [[float("nan")] * 4] * 3),
        ("action_set", "all"),
    ],
    "lspi": [("preferences.kind", "grid_table", "preferences.q"),
             ("preferences.q.weights", [[1.0]])],
}
"""kind → (the field edited, its new value or REMOVE[, the field the error names, when
the edit makes another field wrong])."""
CASES = [(kind, *edit) for kind, edits in EDITS.items() for edit in edits]


def case_id(case):
    kind, field, value = case[:3]
    shown = "removed" if value is REMOVE else "edited" if callable(value) else repr(value)
    return f"{kind}:{field}={shown}"[:80]


@pytest.mark.parametrize("case", CASES, ids=[case_id(c) for c in CASES])
def test_a_bad_policy_file_is_one_line_naming_the_file_and_the_field(
    documents, tmp_path, case
):
    kind, field, value = case[:3]
    named = case[3] if len(case) > 3 else field
    path = tmp_path / f"{kind}.json"
    path.write_text(json.dumps(with_edit(documents[kind], field, value)))
    for load in (agents.load_policy, Policy.load):
        with pytest.raises(ValueError) as caught:
            load(path)
        message = str(caught.value)
        assert "\n" not in message and len(message) < 400, message
        prefix = f"invalid policy file {str(path)!r}: "
        assert message.startswith(prefix), message
        detail = message[len(prefix):]
        assert detail.startswith((f"{named} ", f"{named}:")), message


def test_a_file_that_is_neither_is_one_line(tmp_path):
    path = tmp_path / "other.json"
    for text, detail in [("{}", "expected a policy file (policy_format_version 1) or a "
                                "learner file (format_version 2)"),
                         ("[1]", "a JSON list: expected a JSON object"),
                         ("{", "not JSON")]:
        path.write_text(text)
        with pytest.raises(ValueError) as caught:
            agents.load_policy(path)
        assert str(caught.value).startswith(f"invalid policy file {str(path)!r}: {detail}")
    path.write_text(json.dumps({"format_version": 2, "learner": "policyboost"}))
    with pytest.raises(ValueError, match=r"^invalid learner file .*: params is missing"):
        agents.load_policy(path)
    with pytest.raises(ValueError, match=r"^invalid policy file .*: policy_format_version is "
                                         r"missing: expected 1 \(a learner file is read with "
                                         r"agents.load_policy"):
        Policy.load(path)


def test_an_untrained_learner_has_no_policy_yet():
    with pytest.raises(RuntimeError, match="the learner has no policy yet"):
        agents.make("policyboost").policy  # noqa: B018
