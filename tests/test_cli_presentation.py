"""What ``pb-bench`` shows a person: its ``--help`` texts, the ``envs`` table, ``rollout``'s
lines, ``report``'s progress."""

from __future__ import annotations

import argparse
import re
import shlex

import pytest

import agents
import pb_envs
from agents import configs
from pb_bench.commands import cli
from pb_bench.commands.help_text import plain_text
from pb_bench.reporting.report import write_report
from pb_bench.running.controllers import controllers_for

import report_fixture as fx

COMMANDS = ("envs", "rollout", "record", "report", "leaderboard", "train", "evaluate")
MARKUP = re.compile(r"``|\*\*|:[a-z]+:`")


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    parser = cli.build_parser()
    (commands,) = (a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return commands.choices


def _help(capsys, *args: str) -> str:
    with pytest.raises(SystemExit) as exit_info:
        cli.main([*args, "--help"])
    assert exit_info.value.code == 0
    return capsys.readouterr().out


def test_plain_text_keeps_the_words_and_drops_the_markup():
    rest = """``pb-bench x``: one **bold ``module:name``** and :mod:`pb_bench.running.envs`, with
    :data:`~demos.controls.PACMAN_FPS` and a `plain` role. For example::

        python -m demos.record ENV_ID --out FILE

    - an item that runs on and on
      over two lines
      - a nested item
    """
    assert plain_text(rest, width=40) == (
        "pb-bench x: one bold module:name and\n"
        "pb_bench.running.envs, with PACMAN_FPS\n"
        "and a plain role. For example:\n"
        "\n"
        "    python -m demos.record ENV_ID --out FILE\n"
        "\n"
        "- an item that runs on and on over two\n"
        "  lines\n"
        "  - a nested item"
    )


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_a_plain_description(capsys, command):
    out = _help(capsys, command)
    assert not MARKUP.search(out), MARKUP.search(out)
    usage, description, *_ = out.split("\n\n")
    assert usage.startswith(f"usage: pb-bench {command}")
    assert len(description.split()) >= 10, description


@pytest.mark.parametrize("command", COMMANDS)
def test_every_option_with_a_default_shows_it(capsys, command):
    out = " ".join(_help(capsys, command).split())
    shown = 0
    for action in _subparsers()[command]._actions:
        if not action.option_strings or action.default in (None, False, argparse.SUPPRESS):
            continue
        assert action.help and "default" in action.help, action.option_strings
        rendered = " ".join((action.help % {"default": action.default}).split())
        assert str(action.default) in rendered and rendered in out, action.option_strings
        shown += 1
    assert shown >= {"envs": 0, "record": 1, "report": 1, "evaluate": 0}.get(command, 2)


def test_train_shows_the_iterations_default_and_every_configuration(capsys):
    out = " ".join(_help(capsys, "train").split())
    assert "--iterations N training iterations (default: 100)" in out
    for learner in agents.LEARNERS:
        names = configs.available(learner)
        assert f"{learner}: {', '.join(names) or 'none'}" in out, learner


def test_rollout_says_which_policy_fits_which_env(capsys):
    out = _help(capsys, "rollout")
    assert "--policy NAME" in out and "(default: random)" in out
    for env_id in pb_envs.ENV_IDS:
        fitting = ", ".join(sorted(controllers_for(env_id)))
        assert re.search(rf"^  {env_id}\s+{re.escape(fitting)}$", out, re.MULTILINE), env_id
    assert re.search(r"^  HelicopterHover-PB-v0\s+hover, random$", out, re.MULTILINE)


def test_the_top_level_examples_are_commands_that_parse(capsys):
    out = _help(capsys)
    assert not MARKUP.search(out)
    examples = out[out.index("examples:"):].splitlines()[1:]
    assert len(examples) >= 4
    for line in examples:
        for command in line.split("&&"):
            words = shlex.split(command)
            assert words[0] == "pb-bench"
            assert cli.build_parser().parse_args(words[1:]).command in COMMANDS


def test_the_envs_table_columns_line_up(capsys):
    assert cli.main(["envs"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == list(pb_envs.ENV_IDS)  # one line each
    for column in (" horizon ", "  actions ", "  observations "):
        assert len({line.index(column) for line in lines}) == 1, column
    assert len({re.search(r"horizon +\d+", line).end() for line in lines}) == 1
    helicopter = lines[pb_envs.ENV_IDS.index("HelicopterHover-PB-v0")]
    assert helicopter.endswith(
        "observations Box(12,) float64 in 3 x [-5, 5], 3 x [-20, 20], 3 x [-12.566, 12.566], "
        "3 x [-1, 1]"
    )
    assert "actions Box(4,) float64 in 4 x [-1, 1]  " in helicopter


def test_a_space_is_described_on_one_line():
    import gymnasium as gym
    import numpy as np

    box = gym.spaces.Box(np.array([-1.2, -0.07, 0.0]), np.array([0.6, 0.07, 1.0]), dtype=np.float64)
    assert cli.describe_space(box) == "Box(3,) float64 in [-1.2, 0.6], [-0.07, 0.07], [0, 1]"
    assert cli.describe_space(gym.spaces.Discrete(5)) == "Discrete(5)"
    nested = gym.spaces.Tuple([gym.spaces.Discrete(2), box])
    assert "\n" not in cli.describe_space(nested)


def test_rollout_on_an_env_without_a_goal_prints_no_goal_rate(capsys):
    args = ["--episodes", "2", "--num-envs", "2"]
    assert cli.main(["rollout", "HelicopterHover-PB-v0", *args]) == 0
    helicopter = capsys.readouterr().out
    assert re.search(r"^hovering_steps\s+mean [\d.]+\s+std [\d.]+$", helicopter, re.MULTILINE)
    assert "goal" not in helicopter
    assert cli.main(["rollout", "CorridorWorld-PB-v0", *args]) == 0
    assert re.search(r"^goal reached \d+%$", capsys.readouterr().out, re.MULTILINE)


def test_report_announces_each_stage_before_it_starts(tmp_path, capsys):
    results, out = tmp_path / "results", tmp_path / "out"
    cells = [c for c in fx.fixture_cells(seeds=2, iterations=4) if c["config"]["figure"] == "fig6"]
    for cell in cells:
        fx.write(results, cell)
    seen = []
    write_report(results, out, progress=lambda line: seen.append(
        (line, sorted(p.name for p in out.rglob("*") if p.is_file()))
    ))
    assert seen == [
        (f"reading the result files in {results}", []),
        (f"aggregating the {len(cells)} result files' rows over their seeds", []),
        ("judging the paper's claims", []),
        (f"drawing {out / 'figures' / 'fig6.png'} (1 of 1 figures)", []),
        (f"drawing {out / 'figures' / 'pacman.gif'} if Figure 7 kept a policy", ["fig6.png"]),
        (f"writing {out / 'LEADERBOARD.md'}", ["fig6.png"]),
    ]
    assert cli.main(["report", "--every-file", "--results", str(results), "--out", str(out)]) == 0
    printed = capsys.readouterr()
    assert printed.err.splitlines() == [f"pb-bench report: {line}" for line, _ in seen]
    assert printed.out.startswith(f"{len(cells)} result files of the paper profile")
