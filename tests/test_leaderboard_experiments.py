"""The experiments as data (pb_bench.running.experiments): the shipped figures expand into the
cells the issue names, and every bad file is one clear line naming the file and the key."""

from __future__ import annotations

from collections import Counter

import pytest
from leaderboard_helpers import copy_experiments, edit

import agents
import pb_envs
from pb_bench.results import CELL_KEYS, FIGURES, config_hash
from pb_bench.running.experiments import ExperimentError, expand, figure_cells

CLASSIC = ("CorridorWorld-PB-v0", "MountainCar-PB-v0", "Acrobot-PB-v0")


@pytest.fixture(scope="module")
def paper():
    return expand("paper")


def test_every_cell_has_the_schema_keys_and_a_unique_hash(paper):
    for cell in paper:
        assert tuple(cell.config) == CELL_KEYS
    hashes = [config_hash(cell.config) for cell in paper]
    assert len(set(hashes)) == len(hashes)
    assert all(len(h) == 16 and int(h, 16) >= 0 for h in hashes)


def test_paper_profile_cells_per_figure(paper):
    counts = Counter(cell.config["figure"] for cell in paper)
    # fig1: 7 rates, fig2: 5 depths, fig3: 5 pool pairs, on 2 envs x 10 seeds; fig4: 8
    # learner rows x 3 envs x 10 seeds + 5 controllers + 3 optima; fig5: 3 rows x 10 seeds;
    # fig6: 5 rows x 5 seeds + 2 controllers; fig7: 5 rows x 5 seeds + 3 controllers.
    assert counts == {"fig1": 140, "fig2": 100, "fig3": 100, "fig4": 248, "fig5": 30,
                      "fig6": 27, "fig7": 28}


def test_paper_budgets_and_seeds(paper):
    for cell in paper:
        config = cell.config
        if config["kind"] != "learner":
            assert (config["seed"], config["iterations"], config["n_trajectories"]) == (0, 0, 0)
            continue
        assert config["iterations"] == 100
        assert config["n_trajectories"] == config["params"]["n_trajectories"] == 50
        assert config["evaluation"] == {"every": 10, "episodes": 20, "seed": 1_000_000}
    seeds = {}
    for cell in paper:
        if cell.config["kind"] == "learner":
            seeds.setdefault(cell.config["env_id"], set()).add(cell.config["seed"])
    for env_id in CLASSIC:
        assert seeds[env_id] == set(range(10))
    assert seeds[pb_envs.HELICOPTER_ID] == seeds[pb_envs.PACMAN_ID] == set(range(5))


def test_smoke_profile_is_tiny_on_the_real_envs():
    cells = expand("smoke")
    assert {c.config["figure"] for c in cells} == set(FIGURES)
    for cell in cells:
        config = cell.config
        if config["kind"] == "learner":
            assert (config["seed"], config["iterations"], config["n_trajectories"]) == (0, 2, 4)
            assert config["evaluation"] == {"every": 1, "episodes": 3, "seed": 1_000_000}
        assert "max_episode_steps" not in config["env_kwargs"]


def test_grids_are_the_papers(paper):
    def variants(figure, env_id):
        return sorted({
            tuple(c.config["variant"].values()) for c in paper
            if c.config["figure"] == figure and c.config["env_id"] == env_id
        })

    for env_id in ("MountainCar-PB-v0", "Acrobot-PB-v0"):
        assert variants("fig1", env_id) == [(v,) for v in (0.01, 0.05, 0.1, 0.5, 1.0, 5.0, 10.0)]
        assert variants("fig2", env_id) == [(v,) for v in (10, 50, 100, 150, 200)]
        assert variants("fig3", env_id) == [(0, 0), (1, 10), (10, 1), (10, 10), (10, 100)]
    cell = next(c for c in paper if c.config["figure"] == "fig3" and c.config["variant"] == {
        "pool_best": 10, "pool_uniform": 1})
    # the grid point is in the resolved params, over the default configuration's values
    assert cell.config["params"]["pool_uniform"] == 1
    assert cell.config["params"]["min_leaf_fraction"] == agents.configs.named_params(
        "policyboost", "default")["min_leaf_fraction"]


def test_params_are_the_learners_complete_arguments(paper):
    cell = next(c for c in paper if c.config["figure"] == "fig4" and c.config["learner"] == "nppg"
                and c.config["env_id"] == "Acrobot-PB-v0")
    assert cell.config["config"] == "tuned"
    built = agents.make("nppg", config="tuned", env_id="Acrobot-PB-v0", n_trajectories=50)
    assert cell.config["params"] == built.get_params()


def test_fig4_has_both_protocols_references_and_saved_policies(paper):
    fig4 = [c for c in paper if c.config["figure"] == "fig4"]
    authors = [c for c in fig4 if c.config["protocol"] == "authors"]
    assert {(c.config["learner"], c.config["config"]) for c in authors} == {
        ("policyboost", "authors")}
    assert {c.config["env_id"] for c in authors} == set(CLASSIC)
    optima = [c.config for c in fig4 if c.config["kind"] == "optimum"]
    assert sorted(o["env_id"] for o in optima) == sorted(CLASSIC)
    assert all(o["evaluation"]["episodes"] == 200 for o in optima)
    controllers = {(c.config["env_id"], c.config["controller"]) for c in fig4
                   if c.config["kind"] == "controller"}
    assert ("MountainCar-PB-v0", "velocity-sign") in controllers
    assert ("CorridorWorld-PB-v0", "nearer-exit") in controllers
    saved = {(c.config["env_id"], c.config["seed"]) for c in fig4 if c.save_policy}
    assert saved == {("CorridorWorld-PB-v0", 0), ("MountainCar-PB-v0", 0)}


def test_fig5_records_expected_reward_and_fig7_the_demonstrations(paper):
    assert {c.expected_reward for c in paper if c.config["figure"] == "fig5"} == {True}
    assert not any(c.expected_reward for c in paper if c.config["figure"] != "fig5")
    fig7 = [c.config for c in paper if c.config["figure"] == "fig7"]
    assert all(c["env_kwargs"] == {"decision": "junction"} for c in fig7)
    demo = [c for c in fig7 if c["demonstrations"] == "shipped"]
    assert len(demo) == 10 and {c["label"] for c in demo} == {
        "PolicyBoost_demo", "PolicyBoost_demo (action features)"
    }


def test_a_config_change_changes_the_hash_and_nothing_else(tmp_path):
    folder = copy_experiments(tmp_path)
    before = {config_hash(c.config) for c in figure_cells("fig5", "smoke", folder)}
    edit(folder / "fig5.toml", 'config = "paper"\n',
          'config = "paper"\nparams = { tree_depth = 50 }\n')
    after = {config_hash(c.config) for c in figure_cells("fig5", "smoke", folder)}
    assert len(before - after) == len(after - before) == 1


@pytest.mark.parametrize(
    ("file", "old", "new", "expected"),
    [
        ("fig4.toml", 'label = "LSPI"', 'label = "LSPI"\ncolour = "red"',
         ["fig4.toml", "learners[7].colour", "unknown key"]),
        ("fig4.toml", 'learner = "lspi"', 'learner = "lspj"',
         ["fig4.toml", "learners[7].learner", "'lspj'", "policyboost"]),
        ("fig4.toml", 'config = "tuned"', 'config = "tunde"',
         ["fig4.toml", "learners[4].config", "'tunde'", "tuned, authors"]),
        ("fig1.toml", 'envs = ["MountainCar-PB-v0", "Acrobot-PB-v0"]',
         'envs = ["MountainCar-PB-v1"]',
         ["fig1.toml", "learners[0].envs[0]", "'MountainCar-PB-v1'"]),
        ("fig1.toml", "iterations = 100", 'iterations = "100"',
         ["fig1.toml", "profiles.paper.iterations", "'100'", "expected an int >= 1"]),
        ("fig1.toml", "seeds = 10", "seeds = 0",
         ["fig1.toml", "profiles.paper.seeds", "expected an int >= 1"]),
        ("fig2.toml", "grid = { tree_depth", "grid = { tree_height",
         ["fig2.toml", "learners[0].grid.tree_height", "not a parameter of policyboost"]),
        ("fig2.toml", "grid = { tree_depth = [10, 50, 100, 150, 200] }",
         "grid = { n_trajectories = [10] }", ["learners[0].grid.n_trajectories", "profile's"]),
        ("fig2.toml", "[10, 50, 100, 150, 200]", "[10, 0]",
         ["fig2.toml", "learners[0]", "invalid tree_depth 0"]),
        ("fig3.toml", "variants = [", "grid = { epsilon = [0.0] }\nvariants = [",
         ["fig3.toml", "learners[0].variants", "grid"]),
        ("fig4.toml", 'controller = "velocity-sign"', 'controller = "hover"',
         ["fig4.toml", "controllers[2].controller", "'hover'", "velocity-sign"]),
        ("fig7.toml", 'label = "NPPG"\nlearner = "nppg"',
         'label = "NPPG"\nlearner = "nppg"\ndemonstrations = "shipped"',
         ["fig7.toml", "learners[4].demonstrations", "nppg takes none"]),
        ("fig7.toml", 'label = "NPPG"', 'label = "NPPG"\nprotocol = "authors"',
         ["fig7.toml", "learners[4].protocol", "no fixed start"]),
        ("fig6.toml", 'label = "PolicyBoost (authors)"', 'label = "PolicyBoost (authors)"\n'
         'demonstrations = "shipped"', ["fig6.toml", "learners[1].demonstrations", "PacMan-PB-v0"]),
        ("fig5.toml", "[profiles.smoke]", "[profiles.fast]\nseeds = 1\n[profiles.smoke]",
         ["fig5.toml", "profiles.fast", "unknown key"]),
        ("fig5.toml", "expected_reward = true", "expected_reward = 1",
         ["fig5.toml", "expected_reward", "true or false"]),
        ("fig4.toml", "seeds = [0]", "seeds = [-1]", ["save_policies.seeds[0]", ">= 0"]),
        ("fig4.toml", "[optimum]", "[optimum]\nlabel2 = 1", ["optimum.label2", "unknown key"]),
        ("fig4.toml", 'title = "PolicyBoost against NPPG, REINFORCE, Sarsa(λ) and LSPI"',
         "title = 3", ["fig4.toml", "title is 3", "non-empty string"]),
        ("fig4.toml", "[[learners]]", "[[learners]\n", ["fig4.toml", "not TOML"]),
        ("leaderboard.toml", 'decision = "junction"', 'decision = "corner"',
         ["leaderboard.toml", 'envs."PacMan-PB-v0"', "'corner'"]),
        ("leaderboard.toml", 'decision = "junction"', "fixed_start = true",
         ["leaderboard.toml", "fixed_start", "set by the leaderboard"]),
        ("leaderboard.toml", "seed = 1000000", "seed = -5",
         ["leaderboard.toml", "evaluation.seed", ">= 0"]),
    ],
)
def test_bad_experiment_files_are_one_clear_line(tmp_path, file, old, new, expected):
    folder = copy_experiments(tmp_path)
    edit(folder / file, old, new)
    with pytest.raises(ExperimentError) as error:
        expand("paper", experiments_dir=folder)
    message = str(error.value)
    assert "\n" not in message
    assert message.startswith("invalid experiment file ")
    for part in expected:
        assert part in message


def test_unknown_figures_profiles_and_directories(tmp_path):
    with pytest.raises(ValueError, match=r"unknown figure 'fig8': expected one of fig1, .*fig7"):
        expand("smoke", only=["fig8"])
    with pytest.raises(ValueError, match="unknown profile 'full'"):
        expand("full")
    with pytest.raises(ExperimentError, match="not a directory"):
        expand("smoke", experiments_dir=tmp_path / "missing")
    folder = copy_experiments(tmp_path)
    (folder / "fig6.toml").unlink()  # a directory holds the figures it holds
    assert {c.config["figure"] for c in expand("smoke", experiments_dir=folder)} == set(
        FIGURES) - {"fig6"}
    with pytest.raises(ValueError, match=r"unknown figure 'fig6': expected one of fig1, .*fig7"):
        expand("smoke", only=["fig6"], experiments_dir=folder)
