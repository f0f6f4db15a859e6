"""The ``pb-bench`` command, called in-process."""

from __future__ import annotations

import re

import pytest

import pb_envs
from pb_bench.commands.cli import main


def test_envs_lists_every_id_with_its_horizon(capsys):
    assert main(["envs"]) == 0
    out = capsys.readouterr().out
    for env_id, horizon in zip(pb_envs.ENV_IDS, (200, 2000, 2000, 6000, 4000), strict=True):
        assert re.search(rf"^{env_id}\s+horizon\s+{horizon}\b", out, re.MULTILINE)


def test_rollout_prints_mean_and_std(capsys):
    args = ["rollout", "CorridorWorld-PB-v0", "--episodes", "6", "--num-envs", "3", "--seed", "1"]
    assert main(args) == 0
    out = capsys.readouterr().out
    match = re.search(r"steps\s+mean ([\d.]+)\s+std ([\d.]+)", out)
    assert match is not None
    mean, std = map(float, match.groups())
    assert 1 <= mean <= 200 and std >= 0
    assert re.search(r"return mean -?[\d.]+\s+std [\d.]+", out)
    assert main(args) == 0
    assert capsys.readouterr().out == out  # the same seed, the same numbers


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["rollout", "Pong-v5"], ["'Pong-v5'", *pb_envs.ENV_IDS]),
        (["rollout", "MountainCar-PB-v0", "--policy", "optimal"], ["'optimal'", "random"]),
        (["rollout", "MountainCar-PB-v0", "--episodes", "0"], ["'0'", ">= 1"]),
        (["rollout", "MountainCar-PB-v0", "--seed", "x"], ["'x'", "expected an int"]),
        (["record", "Pong-v5", "--out", "x.npz"], ["'Pong-v5'", "PacMan-PB-v0"]),
        (["record", "PacMan-PB-v0"], ["--out"]),
        (["record", "PacMan-PB-v0", "--out", "x.npz", "--fps", "0"], ["invalid fps 0"]),
    ],
)
def test_bad_arguments_are_clear_errors(capsys, args, expected):
    with pytest.raises(SystemExit) as exit_info:
        main(args)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    for text in expected:
        assert text in err
