"""The ids ``import pb_envs`` registers, from one table, and their scoring read without
building an env (issue 22, part 4)."""

from __future__ import annotations

import importlib

import gymnasium as gym
import pytest

import pb_envs
from pb_core.scoring import GAME_SCORE, HOVERING_STEPS, RETURN, STEPS_TO_GOAL, scoring_of

SCORINGS = {
    "CorridorWorld-PB-v0": STEPS_TO_GOAL,
    "MountainCar-PB-v0": STEPS_TO_GOAL,
    "Acrobot-PB-v0": STEPS_TO_GOAL,
    pb_envs.HELICOPTER_ID: HOVERING_STEPS,
    pb_envs.PACMAN_ID: GAME_SCORE,
}


def entry_class(entry_point: str) -> type:
    module, name = entry_point.split(":")
    return getattr(importlib.import_module(module), name)


@pytest.mark.parametrize("env_id", pb_envs.ENV_IDS)
def test_the_scoring_of_an_id_is_the_scoring_of_its_envs(env_id):
    scoring = pb_envs.episode_scoring(env_id)
    assert scoring == SCORINGS[env_id]
    assert scoring == scoring_of(gym.make(env_id))
    assert scoring == scoring_of(gym.make_vec(env_id, num_envs=2))


@pytest.mark.parametrize("env_id", pb_envs.ENV_IDS)
def test_the_scoring_is_read_without_building_an_env(env_id, monkeypatch):
    spec = gym.spec(env_id)

    def refuse(*args, **kwargs):
        raise AssertionError(f"{env_id} was built")

    for entry_point in (spec.entry_point, spec.vector_entry_point):
        monkeypatch.setattr(entry_class(entry_point), "__init__", refuse)
    monkeypatch.setattr(gym, "make", refuse)
    monkeypatch.setattr(gym, "make_vec", refuse)
    assert pb_envs.episode_scoring(env_id) == SCORINGS[env_id]


def test_an_env_of_another_package_declares_no_scoring():
    assert pb_envs.episode_scoring("CartPole-v1") == RETURN == scoring_of(gym.make("CartPole-v1"))


@pytest.mark.parametrize("bad", ["Pong-v9", "CorridorWorld-PB", "", None, 3, ["Acrobot-PB-v0"]])
def test_an_unknown_id_is_a_one_line_error(bad):
    with pytest.raises(ValueError, match=r"^unknown env id .*: expected a registered") as error:
        pb_envs.episode_scoring(bad)
    assert "\n" not in str(error.value) and repr(bad) in str(error.value)


def test_an_entry_point_that_is_not_a_class_is_a_one_line_error():
    env_id = "FactoryMade-PB-test-v0"
    gym.register(id=env_id, entry_point=lambda: gym.make("CartPole-v1").unwrapped)
    expected = (
        r"^cannot read the scoring of 'FactoryMade-PB-test-v0' without building it: its "
        r"entry point .* is not an env class$"
    )
    try:
        with pytest.raises(ValueError, match=expected):
            pb_envs.episode_scoring(env_id)
    finally:
        del gym.registry[env_id]


def test_the_batched_envs_and_the_helicopter_are_registered_from_one_table():
    assert list(pb_envs.BATCHED_ENVS) == [*pb_envs.CLASSIC_ENV_IDS, pb_envs.HELICOPTER_ID]
    assert (*pb_envs.BATCHED_ENVS, pb_envs.PACMAN_ID) == pb_envs.ENV_IDS
    for env_id, (module, name, horizon) in pb_envs.BATCHED_ENVS.items():
        spec = gym.spec(env_id)
        assert spec.entry_point == f"pb_envs.{module}:{name}Env"
        assert spec.vector_entry_point == f"pb_envs.{module}:{name}VectorEnv"
        env_module = importlib.import_module(f"pb_envs.{module}")
        assert spec.max_episode_steps == horizon == env_module.HORIZON
    classic = {env_id: pb_envs.BATCHED_ENVS[env_id] for env_id in pb_envs.CLASSIC_ENV_IDS}
    assert classic == pb_envs.CLASSIC_ENVS
