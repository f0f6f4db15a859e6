"""Bad input to the learners, each refused in one line before anything changes: non-finite
observations."""

from __future__ import annotations

import re

import numpy as np
import pytest

import agents
import pb_envs  # noqa: F401  (registers the env ids)

CORRIDOR = "CorridorWorld-PB-v0"
LEARNERS = ("policyboost", "nppg", "reinforce", "sarsa", "lspi")


def one_line(error: pytest.ExceptionInfo) -> str:
    message = str(error.value)
    assert "\n" not in message, message
    return message


# ----- non-finite observations -------------------------------------------------------


@pytest.fixture(scope="module")
def corridor_learners():
    """Every learner after one iteration on Corridor World."""
    trained = {}
    for name in LEARNERS:
        learner = agents.make(name, n_trajectories=1 if name == "sarsa" else 3)
        learner.learn(CORRIDOR, 1, seed=0)
        trained[name] = learner
    return trained


@pytest.mark.parametrize("name", LEARNERS)
@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_a_non_finite_observation_is_refused(corridor_learners, name, value):
    learner = corridor_learners[name]
    observations = np.array([[1.0], [2.0], [value]])
    for call in (learner.act, lambda o: learner.act(o, deterministic=True),
                 learner.behaviour_probabilities):
        with pytest.raises(ValueError) as caught:
            call(observations)
        assert one_line(caught) == f"invalid observation {value} in row 2: expected finite numbers"


def test_a_non_numeric_observation_is_refused(corridor_learners):
    with pytest.raises(ValueError) as caught:
        corridor_learners["policyboost"].act([["left"]])
    assert re.fullmatch(
        r"invalid observations \[\['left'\]\]: expected an array of numbers of shape \(n, 1\)",
        one_line(caught),
    )


def test_a_refused_observation_leaves_the_evaluation_stream_untouched():
    learner = agents.make("policyboost", n_trajectories=3, epsilon=0.5)
    learner.learn(CORRIDOR, 1, seed=4)
    twin = agents.make("policyboost", n_trajectories=3, epsilon=0.5)
    twin.learn(CORRIDOR, 1, seed=4)
    with pytest.raises(ValueError):
        learner.act(np.array([[np.nan]]))
    probe = np.linspace(0, 10, 50)[:, None]
    assert np.array_equal(learner.act(probe), twin.act(probe))
