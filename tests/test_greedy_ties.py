"""The deterministic evaluation breaks ties fairly (``protocol.md``): the mode of the
policy, and where several actions share the maximal preference, one of them uniformly at
random, drawn from the evaluation episode's own tie generator."""

import numpy as np

import pb_envs
from agents.policies import GibbsFamily
from agents.policy import Policy
from pb_bench.running.evaluation import (
    TIE_BLOCK,
    EpisodeTies,
    controller_policy,
    evaluate,
    learner_policy,
    tie_generator,
)

JUNCTION = {"env_id": pb_envs.PACMAN_ID, "env_kwargs": {"decision": "junction"},
            "episodes": 30, "seed": 1_000_000}


class ConstantPreferences:
    """Preferences equal for every action (NPPG's on Ms. Pac-Man before its labels move
    Ψ)."""

    def __init__(self, n_actions: int):
        self.n_actions = n_actions

    def values(self, states):
        return np.zeros((len(states), self.n_actions))


def constant_policy(n_actions: int = 5, shape: tuple[int, ...] = (25,)) -> Policy:
    """A Gibbs policy over constant preferences, on observations of ``shape``."""
    return Policy("constant", shape, GibbsFamily(), ConstantPreferences(n_actions))


def test_a_constant_policy_plays_ms_pacman_like_uniformly_random_junction_play():
    constant = evaluate(**JUNCTION, make_decide=learner_policy(constant_policy()),
                        modes=("greedy",))["greedy"]
    random = evaluate(**JUNCTION, make_decide=controller_policy("random", pb_envs.PACMAN_ID),
                      modes=("greedy",))["greedy"]
    assert constant["tie_fraction"] == 1.0
    # Measured: 1,576 against random play's 1,544 over the same 30 games.
    assert 0.8 * random["mean"] < constant["mean"] < 1.25 * random["mean"]

    def first_maximiser(env, mode, seed, ties):
        learner = constant_policy()
        return lambda states, rows: (learner.greedy(states, np.zeros(len(states)))[0], None, None)

    # The rule this replaces, the first maximiser: she always goes UP (70 points).
    old = evaluate(**JUNCTION, make_decide=first_maximiser, modes=("greedy",))["greedy"]
    assert old["mean"] == 70.0 and "tie_fraction" not in old
    assert constant["mean"] > 10 * old["mean"]


def test_the_same_seed_gives_the_same_evaluation():
    policy = learner_policy(constant_policy())
    first = evaluate(**{**JUNCTION, "episodes": 4}, make_decide=policy)
    assert evaluate(**{**JUNCTION, "episodes": 4}, make_decide=policy) == first
    other = evaluate(**{**JUNCTION, "episodes": 4, "seed": 2_000_000}, make_decide=policy)
    assert other["greedy"]["per_episode"] != first["greedy"]["per_episode"]


def test_each_episode_draws_its_ties_from_its_own_seed_whatever_runs_beside_it():
    ties = EpisodeTies(1_000_000, 5)
    drawn = {row: [] for row in range(5)}
    rng = np.random.default_rng(0)
    for _ in range(3 * TIE_BLOCK):  # past two refills of every row's block
        rows = np.flatnonzero(rng.random(5) < 0.6)
        for row, u in zip(rows, ties.uniforms(rows), strict=True):
            drawn[row].append(u)
    for row, values in drawn.items():
        expected = tie_generator(1_000_000 + row).random(len(values))
        assert np.array_equal(values, expected)
    alone = EpisodeTies(1_000_003, 1).uniforms(np.array([0]))
    assert alone[0] == drawn[3][0]
    ties.record(np.array([True, False, False, True]))
    assert (ties.decisions, ties.ties, ties.fraction) == (4, 2, 0.5)
    assert EpisodeTies(0, 1).fraction is None


def test_act_deterministic_breaks_ties_from_its_generator():
    learner = constant_policy(n_actions=4, shape=(2,))
    states = np.zeros((40000, 2))
    actions = learner.act(states, deterministic=True, rng=np.random.default_rng(7))
    # 40,000 tied rows: a standard error of 0.0022 per frequency.
    assert np.allclose(np.bincount(actions, minlength=4) / len(actions), 0.25, atol=0.01)
    again = learner.act(states, deterministic=True, rng=np.random.default_rng(7))
    assert np.array_equal(actions, again)
    assert learner.greedy(states[:3], np.array([0.0, 0.3, 0.99]))[0].tolist() == [0, 1, 3]


def test_a_learned_policys_greedy_evaluation_records_its_ties():
    import agents

    learner = agents.make("nppg", n_trajectories=5)
    learner.learn("CorridorWorld-PB-v0", 1, seed=0)
    result = evaluate("CorridorWorld-PB-v0", {}, 5, 1_000_000, learner_policy(learner))
    assert 0.0 <= result["greedy"]["tie_fraction"] <= 1.0
    assert "tie_fraction" not in result["stochastic"]
    reference = evaluate("CorridorWorld-PB-v0", {}, 5, 1_000_000,
                         controller_policy("nearer-exit", "CorridorWorld-PB-v0"))
    assert "tie_fraction" not in reference["greedy"]

