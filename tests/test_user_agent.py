"""A user's agent on the leaderboard (issue 23, part 2): a learner defined outside the
package (tests/cross_entropy_agent.py) run through a directory of one's own figures, and
the one-line errors of bad ``module:name`` rows and bad figure directories."""

from __future__ import annotations

import re

import pytest

from pb_bench.commands.cli import main
from pb_bench.running.experiments import ExperimentError, expand, figure_names

MINE = """title = "My agent on Corridor World"

[profiles.smoke]
seeds = 1
iterations = 6
n_trajectories = 20
evaluation = {{ episodes = 20 }}

[profiles.paper]
seeds = 2
iterations = 20
n_trajectories = 20

[[learners]]
label = "Cross-entropy (linear)"
learner = "{learner}"
envs = ["CorridorWorld-PB-v0"]

[[controllers]]
label = "Random"
controller = "{controller}"
envs = ["CorridorWorld-PB-v0"]
"""

BAD_AGENTS = '''
NOT_A_CLASS = 3


class NoLearn:
    def __init__(self, n_trajectories=4):
        self.n_trajectories = n_trajectories

    def get_params(self):
        return {"n_trajectories": self.n_trajectories}

    def act(self, observations, deterministic=False, rng=None):
        return observations


class NoRows(NoLearn):
    num_envs = 4

    def learn(self, env, iterations, seed, callback=None):
        return []

    def save(self, path):
        pass

    @classmethod
    def load(cls, path):
        return cls()
'''


def _board(tmp_path, learner="cross_entropy_agent:CrossEntropyLearner", controller="random"):
    folder = tmp_path / "board"
    folder.mkdir(exist_ok=True)
    (folder / "mine.toml").write_text(MINE.format(learner=learner, controller=controller))
    (folder / "bad_user_agents.py").write_text(BAD_AGENTS)
    return folder


def _row(markdown: str, label: str) -> float:
    line = next(line for line in markdown.splitlines() if line.startswith(f"| {label} |"))
    return float(re.match(r"([-0-9.]+)", line.split("|")[4].strip()).group(1))


@pytest.mark.integration
def test_a_learner_from_outside_the_package_gets_a_row_in_the_report(tmp_path, capsys):
    folder, results, out = _board(tmp_path), tmp_path / "results", tmp_path / "report"
    assert main(["leaderboard", "--experiments", str(folder), "--profile", "smoke",
                 "--results", str(results), "--workers", "1"]) == 0
    assert "2 cells run" in capsys.readouterr().out
    assert main(["report", "--experiments", str(folder), "--profile", "smoke",
                 "--results", str(results), "--out", str(out)]) == 0
    markdown = (out / "LEADERBOARD.md").read_text()
    assert "## My agent on Corridor World" in markdown
    assert "(figures/mine.png)" in markdown and (out / "figures" / "mine.png").is_file()
    learned, random = _row(markdown, "Cross-entropy (linear)"), _row(markdown, "Random")
    assert learned < 0.6 * random  # steps to an exit: the learner beats random walking
    for paper_only in ("## The paper's claims", "## Figure", "## Policies", "## Ms. Pac-Man"):
        assert paper_only not in markdown


@pytest.mark.parametrize(
    ("learner", "controller", "expected"),
    [
        ("no_such_module:Learner", "random", ["learners[0].learner", "cannot import"]),
        ("bad_user_agents:Missing", "random", ["has no 'Missing'"]),
        ("bad_user_agents:NOT_A_CLASS", "random", ["a int, expected a learner class"]),
        ("bad_user_agents:NoLearn", "random", ["without learn, save, load"]),
        ("cross_entropy_agent:CrossEntropyLearner", "numpy:pi",
         ["controllers[0].controller", "a float, expected a class or a factory"]),
        ("cross_entropy_agent:CrossEntropyLearner", "no_such_module:Controller",
         ["controllers[0].controller", "cannot import"]),
    ],
)
def test_a_bad_module_name_row_is_one_line(tmp_path, learner, controller, expected):
    folder = _board(tmp_path, learner, controller)
    with pytest.raises(ExperimentError) as error:
        expand("smoke", experiments_dir=folder)
    message = str(error.value)
    assert "\n" not in message and message.startswith("invalid experiment file ")
    for part in expected:
        assert part in message


def test_a_learner_that_returns_no_records_fails_its_cell_in_one_line(tmp_path):
    from pb_bench.running.cells import run_cell

    cell = next(c for c in expand("smoke", experiments_dir=_board(
        tmp_path, "bad_user_agents:NoRows")) if c.config["kind"] == "learner")
    with pytest.raises(ValueError, match=r"^invalid learner 'bad_user_agents:NoRows': learn "
                       r"returned 0 records, expected one per iteration \(6\)"):
        run_cell(cell)


def test_a_directory_of_ones_own_figures(tmp_path):
    folder = _board(tmp_path)
    assert figure_names(folder) == ("mine",)
    cells = expand("smoke", experiments_dir=folder)
    assert [c.config["figure"] for c in cells] == ["mine", "mine"]
    assert cells[0].config["evaluation"] == {"every": 1, "episodes": 20, "seed": 1000000}
    assert cells[0].config["params"]["n_trajectories"] == 20 and not cells[0].save_policy
    (folder / "my figure.toml").write_text(MINE)
    with pytest.raises(ExperimentError, match=r"'my figure.toml' is no figure's name"):
        expand("smoke", experiments_dir=folder)
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "leaderboard.toml").write_text("")
    with pytest.raises(ExperimentError, match=r"no figure files \(expected at least one"):
        expand("smoke", experiments_dir=empty)
