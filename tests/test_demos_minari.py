"""Export to Minari (the ``minari`` extra), when minari is installed."""

from __future__ import annotations

import numpy as np
import pytest
from demo_helpers import corridor_episode

import demos
from demos.format import read, save

minari = pytest.importorskip("minari")
# minari asks for an author e-mail and an evaluation env; these tests need neither.
pytestmark = pytest.mark.filterwarnings("ignore::UserWarning:minari")


@pytest.fixture
def datasets(tmp_path, monkeypatch):
    folder = tmp_path / "minari"
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(folder))
    return folder


@pytest.mark.slow
def test_export_of_pacman_demos_round_trips(tmp_path, datasets):
    path = tmp_path / "two.npz"
    episodes = read(demos.SHIPPED_DEMOS)[8:10]
    save(path, episodes)
    dataset = demos.to_minari(path, "policyboost/pacman-demos-v0", author="tests")
    assert dataset.total_episodes == 2
    assert dataset.total_steps == sum(e.length for e in episodes)
    loaded = minari.load_dataset("policyboost/pacman-demos-v0")
    trajectories = demos.load(path)
    for exported, episode, trajectory in zip(
        loaded.iterate_episodes(), episodes, trajectories, strict=True
    ):
        np.testing.assert_array_equal(exported.actions, episode.actions)
        np.testing.assert_array_equal(exported.rewards, episode.rewards)
        # Minari keeps the final observation too: one more than the steps.
        assert exported.observations.shape == (episode.length + 1, 25)
        np.testing.assert_array_equal(exported.observations[:-1], trajectory.states)
        assert bool(exported.terminations[-1]) == episode.terminated
    assert "scripted, not human" in loaded.storage.metadata["algorithm_name"]
    assert loaded.spec.env_spec.id == "PacMan-PB-v0"
    assert loaded.spec.env_spec.kwargs == episodes[0].env_kwargs


@pytest.mark.slow
def test_export_in_grid_mode_and_one_env_per_dataset(tmp_path, datasets):
    path = tmp_path / "corridor.npz"
    save(path, [corridor_episode(1), corridor_episode(2)])
    dataset = demos.to_minari(path, "policyboost/corridor-demos-v0")
    assert dataset.total_episodes == 2
    mixed = tmp_path / "mixed.npz"
    save(mixed, [corridor_episode(1), read(demos.SHIPPED_DEMOS)[9]])
    with pytest.raises(ValueError, match="its episodes use 2 env settings"):
        demos.to_minari(mixed, "policyboost/mixed-v0")
    one = tmp_path / "one.npz"
    save(one, read(demos.SHIPPED_DEMOS)[9:])
    grid = demos.to_minari(one, "policyboost/pacman-grid-v0", obs_type="grid")
    (exported,) = grid.iterate_episodes()
    assert exported.observations.shape[1:] == (9, 31, 28)
