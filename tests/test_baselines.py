"""Every baseline behind the common interface: registry, named configs, bad input, round trips."""

import numpy as np
import pytest

import agents
import pb_envs  # noqa: F401  (registers the env ids)
from agents.configs import available, named_params

BASELINES = ("nppg", "reinforce", "sarsa", "lspi")


def test_every_baseline_is_registered_and_built_by_name():
    for name in BASELINES:
        learner = agents.make(name)
        assert learner.name == name and isinstance(learner, agents.Learner)
        assert type(learner)(**learner.get_params()).get_params() == learner.get_params()


def test_unknown_learner_names_are_clear_errors():
    with pytest.raises(ValueError, match="unknown learner 'sarsa-lambda': expected one of"):
        agents.make("sarsa-lambda")
    with pytest.raises(ValueError, match="unknown learner 'q'"):
        named_params("q", "tuned", "MountainCar-PB-v0")


@pytest.mark.parametrize(
    ("name", "params", "message"),
    [
        ("nppg", {"step_size": 0.0}, "invalid step_size 0.0"),
        ("nppg", {"stationary_rate": 1.5}, "invalid stationary_rate 1.5"),
        ("nppg", {"epsilon": -0.1}, "invalid epsilon -0.1"),
        ("reinforce", {"bins": 0}, "invalid bins 0"),
        ("reinforce", {"n_trajectories": 2.5}, "invalid n_trajectories 2.5"),
        ("sarsa", {"trace_decay": 1.1}, "invalid trace_decay 1.1"),
        ("sarsa", {"order": -1}, "invalid order -1"),
        ("sarsa", {"step_size": 0}, "invalid step_size 0"),
        ("lspi", {"ridge": -1e-3}, "invalid ridge -0.001"),
        ("lspi", {"max_policy_iterations": 0}, "invalid max_policy_iterations 0"),
        ("lspi", {"discount": 2}, "invalid discount 2"),
    ],
)
def test_bad_hyperparameters_are_clear_errors(name, params, message):
    with pytest.raises(ValueError, match=message):
        agents.make(name, **params)


@pytest.mark.parametrize("name", BASELINES)
def test_bad_seeds_envs_and_unlearned_policies_are_clear_errors(name):
    learner = agents.make(name, n_trajectories=2)
    with pytest.raises(ValueError, match="invalid seed '1'"):
        learner.learn("CorridorWorld-PB-v0", 1, seed="1")
    with pytest.raises(ValueError, match="unknown env id 'Pong-v5'"):
        learner.learn("Pong-v5", 1, seed=0)
    with pytest.raises(RuntimeError, match="no policy yet"):
        learner.behaviour_probabilities(np.zeros((1, 1)))


@pytest.mark.parametrize("name", BASELINES)
def test_save_and_load_round_trip_exactly_through_agents_load(name, tmp_path):
    learner = agents.make(name, n_trajectories=3)
    history = learner.learn("CorridorWorld-PB-v0", 2, seed=3)
    assert [r.iteration for r in history] == [1, 2]
    assert history[-1].env_steps >= history[0].env_steps > 0
    learner.save(tmp_path / f"{name}.json")
    loaded = agents.load(tmp_path / f"{name}.json")
    assert type(loaded) is type(learner) and loaded.get_params() == learner.get_params()
    states = np.linspace(-1.0, 11.0, 97)[:, None]
    assert np.array_equal(
        loaded.behaviour_probabilities(states), learner.behaviour_probabilities(states)
    )
    assert np.array_equal(
        loaded.act(states, deterministic=True, rng=np.random.default_rng(0)),
        learner.act(states, deterministic=True, rng=np.random.default_rng(0)),
    )
    assert np.allclose(learner.behaviour_probabilities(states).sum(axis=1), 1.0, atol=1e-12)


def test_nppg_named_configurations_are_the_papers_and_the_authors():
    assert available("nppg") == ("tuned", "authors")
    assert named_params("nppg", "tuned", "MountainCar-PB-v0") == {
        "step_size": 0.1, "epsilon": 0.2, "stationary_rate": 0.7,
    }
    assert named_params("nppg", "tuned", "Acrobot-PB-v0") == {
        "step_size": 0.08, "epsilon": 0.1, "stationary_rate": 0.3,
    }
    assert named_params("nppg", "tuned", "CorridorWorld-PB-v0") == {
        "step_size": 0.05, "epsilon": 0.1, "stationary_rate": 0.5,
    }
    # The authors' code: the same settings through the greedy sampler, m = 30 on Corridor.
    assert named_params("nppg", "authors", "CorridorWorld-PB-v0") == {
        "sampling": "greedy", "step_size": 0.05, "epsilon": 0.1, "stationary_rate": 0.5,
        "n_trajectories": 30,
    }
    learner = agents.make("nppg", config="authors", env_id="Acrobot-PB-v0")
    assert (learner.step_size, learner.epsilon, learner.sampling) == (0.08, 0.1, "greedy")
    assert learner.n_trajectories == 50


def test_missing_named_configurations_are_clear_errors():
    with pytest.raises(ValueError, match="invalid env_id 'PacMan-PB-v0' for configuration "
                                         "'tuned' of 'nppg': it is set per env"):
        named_params("nppg", "tuned", "PacMan-PB-v0")
    with pytest.raises(ValueError, match="unknown configuration 'best' of 'nppg': expected "
                                         "one of tuned, authors"):
        agents.make("nppg", config="best")
    with pytest.raises(ValueError, match="'lspi' has no named configurations"):
        named_params("lspi", "tuned", "MountainCar-PB-v0")
