"""pb-bench report on synthetic result files (tests/report_fixture.py): the table numbers,
the claims' verdicts, byte-identical regeneration, the policy maps, bad files."""

from __future__ import annotations

import hashlib
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

import agents
from pb_bench.commands.cli import main
from pb_bench.reporting import report as pb_report
from pb_bench.reporting import stats
from pb_bench.reporting.aggregate import row_table
from pb_bench.reporting.claims import evaluate_claims
from pb_bench.reporting.figures import greedy_map
from pb_bench.reporting.report import leaderboard_markdown, write_report
from pb_bench.reporting.tables import load_results
from pb_bench.results import ResultFileError, config_hash

import report_fixture as fx

FIGURE_NAMES = [f"fig{k}.png" for k in range(1, 8)]


@pytest.fixture(scope="module")
def reported(tmp_path_factory):
    """The full fixture, reported twice: by the CLI into out1, by write_report into out2."""
    root = tmp_path_factory.mktemp("report")
    fx.write_fixture(root / "results", seeds=3, iterations=8)
    arguments = ["--every-file", "--results", str(root / "results"), "--out", str(root / "out1")]
    assert main(["report", *arguments]) == 0
    write_report(root / "results", root / "out2")
    return root


def _table_line(markdown: str, label: str, protocol: str = "paper") -> list[str]:
    """The cells of the first table line of ``label`` and ``protocol`` in ``markdown``."""
    for line in markdown.splitlines():
        cells = [cell.strip() for cell in line.strip("|").split("|")]
        if len(cells) > 2 and cells[0] == label and cells[2] == protocol:
            return cells
    raise AssertionError(f"no line for {label} ({protocol})")


def _verdict(markdown: str, claim: str, protocol: str = "paper") -> str:
    match = re.search(rf"^\| {claim} \| [^|]+ \| {protocol} \| \*\*([^*]+)\*\* \|", markdown, re.M)
    assert match is not None, claim
    return match.group(1)


@pytest.mark.integration
def test_cli_writes_the_leaderboard_and_every_figure(reported, capsys):
    out = reported / "out1"
    assert (out / "LEADERBOARD.md").is_file()
    for name in FIGURE_NAMES:
        assert (out / "figures" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (out / "figures" / "policies.png").exists()
    markdown = (out / "LEADERBOARD.md").read_text()
    assert "Not drawn: no Figure 4 learner cell" in markdown
    assert "from 192 result files in `../results/`" in markdown


@pytest.mark.integration
def test_table_numbers_are_the_hand_computed_ones(reported):
    markdown = (reported / "out1" / "LEADERBOARD.md").read_text()
    mountain_car = markdown.index("`MountainCar-PB-v0`", markdown.index("## Figure 4"))
    # PolicyBoost's last greedy evaluations are 95, 100, 105: the mean is 100, the IQM of
    # n = 3 is the mean, and the 95% interval is [95, 105]: every one of the 27 resamples
    # is equally likely, the all-95 and all-105 ones (1/27 each) fill the 2.5% tails.
    cells = _table_line(markdown[mountain_car:], "PolicyBoost (default)")
    assert cells[1:] == ["learner", "paper", "100 [95.0, 105]", "5.0%", "100", "100", "105",
                         "3", "8 × 50", cells[10], "11.0 s"]
    assert stats.bootstrap_ci([95.0, 100.0, 105.0]) == (95.0, 105.0)
    cells = _table_line(markdown[mountain_car:], "PolicyBoost (default)", "authors")
    assert cells[3:6] == ["140 [130, 150]", "5.0%", "140"]
    cells = _table_line(markdown[mountain_car:], "random")
    assert cells[1:9] == ["controller", "paper", "1,950 [1,950, 1,951]", "–", "1,950", "1,950",
                          "1,950", "2"]
    cells = _table_line(markdown[mountain_car:], "optimum")
    assert cells[3] == "86.1 [86.1, 86.1]"
    acrobot = markdown.index("`Acrobot-PB-v0`", mountain_car)
    cells = _table_line(markdown[acrobot:], "NPPG (tuned)")
    assert cells[3:7] == ["350 [300, 400]", "5.0%", "350", "350"]
    # The env steps per seed are the files' own: the mean over the three seeds.
    results = load_results(reported / "results")
    part = results.cells[(results.cells["figure"] == "fig4")
                         & (results.cells["env_id"] == fx.MOUNTAIN_CAR)
                         & (results.cells["label"] == "PolicyBoost (default)")
                         & (results.cells["protocol"] == "paper")]
    steps = part["env_steps"].mean()
    expected = f"{steps / 1e3:.0f} k" if steps >= 1e4 else f"{steps:,.0f}"
    cells = _table_line(markdown[mountain_car:], "PolicyBoost (default)")
    assert cells[10] == expected


@pytest.mark.integration
def test_grid_rows_in_grid_order(reported):
    markdown = (reported / "out1" / "LEADERBOARD.md").read_text()
    section = markdown[markdown.index("## Figure 1"):markdown.index("## Figure 2")]
    table = section[section.index("`MountainCar-PB-v0`"):section.index("`Acrobot-PB-v0`")]
    values = re.findall(r"^\| PolicyBoost \(default\) \| learner \| paper \| ([\d.]+) \|", table,
                        re.M)
    assert values == ["0.01", "0.05", "0.1", "0.5", "1", "5", "10"]


@pytest.mark.integration
def test_every_claim_holds_on_the_fixture(reported):
    markdown = (reported / "out1" / "LEADERBOARD.md").read_text()
    for claim in ("C1", "C2", "C3", "C4", "C5", "C6", "C7"):
        assert _verdict(markdown, claim) == "holds", claim
    # The authors protocol has one Figure 4 row: its claims are not measured, by name.
    assert _verdict(markdown, "C1", "authors") == (
        "not measured (cells missing: fig4 CorridorWorld-PB-v0 PolicyBoost (default), "
        "fig4 Acrobot-PB-v0 PolicyBoost (default))"
    )
    assert "| C3 | " in markdown and not re.search(r"^\| C3 \| [^|]+ \| authors", markdown, re.M)
    assert "*near the optimum* = at most 1.2× its steps" in markdown


@pytest.mark.integration
def test_regenerating_gives_the_same_bytes(reported):
    first, second = reported / "out1", reported / "out2"
    names = ["LEADERBOARD.md", *(f"figures/{name}" for name in FIGURE_NAMES)]
    assert sorted(p.relative_to(first).as_posix() for p in first.rglob("*") if p.is_file()) == \
        sorted(names)
    for name in names:
        assert (first / name).read_bytes() == (second / name).read_bytes(), name
    assert b"Software" not in (first / "figures" / "fig4.png").read_bytes()


def _claims(results_dir: Path) -> dict[tuple[str, str], str]:
    results = load_results(results_dir)
    rows = row_table(results, resamples=500)
    return {(v.claim, v.protocol): v.verdict for v in evaluate_claims(rows, results, 500)}


def _write(results_dir: Path, cells: list[dict]) -> None:
    for cell in cells:
        fx.write(results_dir, cell)


def test_missing_cells_are_not_measured(tmp_path):
    cells = fx.fixture_cells(seeds=2, iterations=4)
    dropped = ("fig2", fx.ACROBOT, {"tree_depth": 150})
    keep = [c for c in cells if c["config"]["figure"] in ("fig4", "fig2")
            and (c["config"]["figure"], c["config"]["env_id"], c["config"]["variant"]) != dropped]
    _write(tmp_path, keep)
    verdicts = _claims(tmp_path)
    assert verdicts[("C1", "paper")] == "holds"
    assert verdicts[("C3", "paper")] == (
        "not measured (cells missing: fig1 MountainCar-PB-v0 PolicyBoost η 0.01, 0.05, 0.1, 0.5, "
        "1, 5, 10, fig1 Acrobot-PB-v0 PolicyBoost η 0.01, 0.05, 0.1, 0.5, 1, 5, 10, "
        "fig2 Acrobot-PB-v0 PolicyBoost depth 150)"
    )
    assert verdicts[("C5", "paper")] == (
        "not measured (cells missing: fig5 MountainCar-PB-v0 PolicyBoost (default), "
        "fig5 MountainCar-PB-v0 NPPG)"
    )
    for claim in ("C4", "C6", "C7"):
        assert verdicts[(claim, "paper")].startswith("not measured (cells missing: fig"), claim


def test_claims_that_do_not_hold(tmp_path):
    cells = fx.fixture_cells(seeds=3, iterations=4)
    changed = []
    for cell in cells:
        config = cell["config"]
        if (config["figure"], config["env_id"], config["learner"], config["protocol"]) == (
                "fig4", fx.ACROBOT, "policyboost", "paper"):
            # 1.3x the optimum, and level with REINFORCE's [200, 300]: C1 and C2 fail.
            cell = fx.document(config, 200.0 + 10 * config["seed"])
        if (config["figure"], config["variant"]) == ("fig3", {"pool_best": 0, "pool_uniform": 0}):
            cell = fx.document(config, 140.0)  # 1.4x the best: worse, not much worse
        if config["figure"] == "fig7" and config["demonstrations"] == "shipped":
            cell = fx.document(config, 2500.0 + 100 * config["seed"], start=300.0)
        changed.append(cell)
    _write(tmp_path, changed)
    verdicts = _claims(tmp_path)
    for claim in ("C1", "C2", "C4", "C7"):
        assert verdicts[(claim, "paper")] == "does not hold", claim
    for claim in ("C3", "C5", "C6"):
        assert verdicts[(claim, "paper")] == "holds", claim


def test_c6_and_c5_fail_when_nppg_learns_as_well(tmp_path):
    cells = fx.fixture_cells(seeds=3, iterations=8)
    changed = []
    ramp = np.linspace(0.0, 1.0, 8)
    for cell in cells:
        config = cell["config"]
        if config["learner"] == "nppg" and config["figure"] == "fig6":
            cell = fx.document(config, 300.0 + config["seed"])
        if config["learner"] == "nppg" and config["figure"] == "fig5":
            cell = fx.document(config, 500.0, expected_reward=-0.5 + 1.1 * ramp)
        changed.append(cell)
    _write(tmp_path, changed)
    verdicts = _claims(tmp_path)
    assert verdicts[("C6", "paper")] == "does not hold"
    assert verdicts[("C5", "paper")] == "does not hold"


def test_c2s_evidence_says_ahead_of_behind_and_level_with(tmp_path):
    cells = []
    for cell in fx.fixture_cells(seeds=3, iterations=4):
        config = cell["config"]
        if config["figure"] != "fig4":
            continue
        if (config["learner"], config["protocol"]) == ("policyboost", "paper"):
            if config["env_id"] == fx.CORRIDOR:  # above both baselines' [24, 27]: behind
                cell = fx.document(config, 40.0 + config["seed"])
            if config["env_id"] == fx.ACROBOT:  # inside REINFORCE's [200, 300]: level
                cell = fx.document(config, 200.0 + 10 * config["seed"])
        cells.append(cell)
    _write(tmp_path, cells)
    results = load_results(tmp_path)
    rows = row_table(results, resamples=200)
    evidence = next(v.evidence for v in evaluate_claims(rows, results, 200)
                    if (v.claim, v.protocol) == ("C2", "paper"))
    assert "CorridorWorld-PB-v0: 41.0 [40.0, 42.0], behind NPPG (tuned) 25.0" in evidence
    assert ", behind REINFORCE 26.0" in evidence
    assert "ahead of NPPG (tuned) 500" in evidence
    assert "level with REINFORCE 250 [200, 300]" in evidence
    assert "behind of" not in evidence and "level of" not in evidence


def _train(env_id: str, path: Path) -> agents.Learner:
    learner = agents.make("policyboost", n_trajectories=6)
    learner.learn(f"pb_envs:{env_id}", iterations=2, seed=0)
    learner.save(path)
    return agents.load(path)


@pytest.mark.slow
def test_policies_png_from_saved_learners(tmp_path):
    results, out = tmp_path / "results", tmp_path / "out"
    saved = {env: _train(env, tmp_path / f"{env}.json") for env in (fx.CORRIDOR, fx.MOUNTAIN_CAR)}
    for cell in fx.fixture_cells(seeds=2, iterations=4):
        config = cell["config"]
        if config["figure"] != "fig4":
            continue
        if config["kind"] == "learner" and config["env_id"] in saved:
            policy = f"fig4/{cell['hash']}.policy.json"
            (results / "fig4").mkdir(parents=True, exist_ok=True)
            shutil.copy(tmp_path / f"{config['env_id']}.json", results / policy)
            cell = {**cell, "policy_file": policy}
        fx.write(results, cell)
    (out / "figures").mkdir(parents=True)
    (out / "figures" / "fig1.png").write_bytes(b"stale")
    report = write_report(results, out)
    assert [p.name for p in report.figures] == ["fig4.png", "policies.png"]
    assert not (out / "figures" / "fig1.png").exists()  # no results for it any more
    markdown = report.markdown.read_text()
    assert "![The greedy action maps](figures/policies.png)" in markdown
    assert "η\n\nNot measured: no result files for this figure." in markdown
    first = (out / "figures" / "policies.png").read_bytes()
    write_report(results, out)
    assert (out / "figures" / "policies.png").read_bytes() == first
    # The map is the learner's greedy action at each grid state.
    actions, extents = greedy_map(saved[fx.MOUNTAIN_CAR].act, fx.MOUNTAIN_CAR)
    assert actions.shape == (160, 240) and extents == [(-1.2, 0.6), (-0.07, 0.07)]
    positions, velocities = np.meshgrid(np.linspace(-1.2, 0.6, 240), np.linspace(-0.07, 0.07, 160))
    states = np.column_stack((positions.ravel(), velocities.ravel()))
    assert states[101 * 240 + 17].tolist() == [np.linspace(-1.2, 0.6, 240)[17],
                                               np.linspace(-0.07, 0.07, 160)[101]]
    expected = saved[fx.MOUNTAIN_CAR].act(states, deterministic=True,
                                          rng=np.random.default_rng(0))
    assert actions[101, 17] == expected[101 * 240 + 17]
    assert np.array_equal(actions.ravel(), expected)
    corridor, _ = greedy_map(saved[fx.CORRIDOR].act, fx.CORRIDOR)
    assert corridor.shape == (1, 400) and set(np.unique(corridor)) <= {0, 1}


def _tree(folder: Path) -> dict[str, bytes | None]:
    """Every file and folder under ``folder``, hidden ones too: its bytes, None for a folder."""
    return {p.relative_to(folder).as_posix(): None if p.is_dir() else p.read_bytes()
            for p in sorted(folder.rglob("*"))}


@pytest.mark.slow  # three reports of Figure 5: about 6 s
def test_a_report_that_fails_after_its_figures_leaves_the_old_one_whole(tmp_path, monkeypatch):
    results, out = tmp_path / "results", tmp_path / "out"
    cells = [c for c in fx.fixture_cells(seeds=2, iterations=4) if c["config"]["figure"] == "fig5"]
    _write(results, cells)
    write_report(results, out)
    (out / "notes.txt").write_text("not the report's")
    (out / "figures" / "fig1.png").write_bytes(b"a figure of results since deleted")
    before = _tree(out)
    changed = cells[0]
    fx.write(results, fx.document(changed["config"], 2 * changed["evaluations"][-1]["greedy"][
        "mean"]))

    def fail_after_the_figures(results_table, path):
        assert (path.parent / "fig5.png").read_bytes() != before["figures/fig5.png"]
        raise RuntimeError("the GIF failed")

    with monkeypatch.context() as patch:
        patch.setattr(pb_report, "pacman_gif", fail_after_the_figures)
        with pytest.raises(RuntimeError, match="the GIF failed"):
            write_report(results, out)
    assert _tree(out) == before
    written = write_report(results, out)
    assert written.figures == (out / "figures" / "fig5.png",)
    after = _tree(out)
    assert sorted(after) == ["LEADERBOARD.md", "figures", "figures/fig5.png", "notes.txt"]
    assert after["figures/fig5.png"] != before["figures/fig5.png"]
    assert after["LEADERBOARD.md"] != before["LEADERBOARD.md"]
    plain = tmp_path / "plain"
    plain.mkdir()
    assert (out / "figures").stat().st_mode == plain.stat().st_mode


# ----- bad files -------------------------------------------------------------------


def _one_cell(tmp_path: Path) -> tuple[Path, dict]:
    cell = fx.document(fx.config("fig4", fx.CORRIDOR, "learner", "REINFORCE", 0,
                                 learner="reinforce", iterations=4, every=2), 30.0)
    return fx.write(tmp_path, cell), cell


def _rewrite(path: Path, document: dict, name: str | None = None) -> Path:
    target = path.with_name(name) if name else path
    if target != path:
        path.unlink()
    target.write_text(json.dumps(document))
    return target


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: "{not json", "not readable JSON"),
        (lambda d: {**d, "format_version": 2}, "field 'format_version' is 2, expected 1"),
        (lambda d: {k: v for k, v in d.items() if k != "metric"}, "field 'metric' is missing"),
        (lambda d: {**d, "config": {k: v for k, v in d["config"].items() if k != "seed"}},
         "field 'config.seed' is missing"),
        (lambda d: {**d, "config": {**d["config"], "seed": 1}},
         "field 'hash' is '{hash}' but the config hashes to"),
        (lambda d: {**d, "config": {**d["config"], "kind": "teacher"}},
         "field 'config.kind' is 'teacher', expected one of learner, controller, optimum"),
        (lambda d: {**d, "history": d["history"][:-1]},
         "field 'history' holds 3 iterations, expected 4"),
        (lambda d: {**d, "evaluations": d["evaluations"][:-1]},
         "field 'evaluations' end at iteration 2, expected an evaluation after the last"),
        (lambda d: {**d, "history": [{**d["history"][0], "mean_metric": float("nan")},
                                     *d["history"][1:]]},
         "field 'history[0].mean_metric' is nan, expected a finite number"),
        (lambda d: {**d, "evaluations": [
            {**d["evaluations"][0], "greedy": {"mean": "30", "per_episode": []}},
            *d["evaluations"][1:]]},
         "field 'evaluations[0].greedy.mean' is '30', expected a number"),
        (lambda d: {**d, "evaluations": [
            {**d["evaluations"][0], "greedy": {**d["evaluations"][0]["greedy"],
                                               "tie_fraction": 1.5}},
            *d["evaluations"][1:]]},
         "field 'evaluations[0].greedy.tie_fraction' is 1.5, expected a fraction in [0, 1]"),
        (lambda d: {**d, "policy_file": "fig4/absent.policy.json"},
         "field 'policy_file' is 'fig4/absent.policy.json', not a file in the results directory"),
        (lambda d: {**d, "evaluations": [
            d["evaluations"][0],
            {**d["evaluations"][1], "stochastic": {"mean": 99.0, "per_episode": [30.5, 31.5]}}]},
         "field 'evaluations[1].stochastic.mean' is 99.0 but the mean of its 2 per_episode "
         "values is 31.0 (an edited or damaged file)"),
        (lambda d: {**d, "evaluations": [
            {**d["evaluations"][0], "greedy": {"mean": 30.0, "per_episode": []}},
            d["evaluations"][1]]},
         "field 'evaluations[0].greedy.per_episode' is empty, expected the value of each "
         "evaluation episode"),
    ],
)
def test_a_bad_file_is_one_clear_error(tmp_path, change, message):
    path, document = _one_cell(tmp_path)
    changed = change(document)
    if isinstance(changed, str):
        path.write_text(changed)
    else:
        _rewrite(path, changed)
    with pytest.raises(ResultFileError) as error:
        load_results(tmp_path)
    text = str(error.value)
    assert text.startswith(f"invalid result file '{path}': ")
    assert message.format(hash=document["hash"]) in text
    assert "\n" not in text


def test_an_edited_final_score_is_refused_not_reported(tmp_path, capsys):
    # The summary is the mean of the per-episode values: a file whose final greedy mean
    # was edited to 1.0 over episodes of 2,000 steps is refused, never reported as 1.0.
    path, _ = _one_cell(tmp_path / "results")
    edited = json.loads(path.read_text())
    edited["evaluations"][-1]["greedy"] = {"mean": 1.0, "per_episode": [2000.0, 2000.0, 2000.0]}
    path.write_text(json.dumps(edited))
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exit_info:
        main(["report", "--every-file", "--results", str(tmp_path / "results"), "--out", str(out)])
    assert exit_info.value.code == 2
    assert capsys.readouterr().err.splitlines() == [
        f"pb-bench report: reading the result files in {tmp_path / 'results'}",
        f"pb-bench report: error: invalid result file '{path}': field "
        "'evaluations[1].greedy.mean' is 1.0 but the mean of its 3 per_episode values is "
        "2000.0 (an edited or damaged file)"]
    assert not out.exists()


def test_a_file_under_another_name_or_folder_is_an_error(tmp_path):
    path, document = _one_cell(tmp_path)
    renamed = _rewrite(path, document, "0123456789abcdef.json")
    with pytest.raises(ResultFileError, match=r"field 'hash' is '\w+' but the file is named "
                                              r"'0123456789abcdef\.json'"):
        load_results(tmp_path)
    moved = tmp_path / "fig5" / path.name
    moved.parent.mkdir()
    renamed.unlink()
    moved.write_text(json.dumps(document))
    with pytest.raises(ResultFileError, match=r"field 'config\.figure' is 'fig4' but the file "
                                              r"is in 'fig5'"):
        load_results(tmp_path)


def test_two_configurations_of_one_row_are_an_error(tmp_path):
    path, document = _one_cell(tmp_path)
    config = {**document["config"], "seed": 1, "params": {"step_size": 0.5}}
    other = fx.write(tmp_path, fx.document(config, 31.0))
    first, second = sorted([path, other])
    with pytest.raises(ResultFileError) as error:
        load_results(tmp_path)
    assert str(error.value).startswith(f"invalid result file '{second}': field 'config.params'")
    assert f"but '{first}', a cell of the same row (REINFORCE, CorridorWorld-PB-v0, fig4)" in str(
        error.value)


def test_other_files_are_not_result_files(tmp_path):
    path, _ = _one_cell(tmp_path)
    (path.parent / f".{path.name}.x1.tmp").write_text("{partial")
    (path.parent / f"{path.stem}.policy.json").write_text("{}")
    assert len(load_results(tmp_path).cells) == 1


def test_the_hash_is_the_canonical_json_digest():
    config = {"b": [1, 2.5], "a": {"y": None, "x": "é"}}
    canonical = '{"a":{"x":"\\u00e9","y":null},"b":[1,2.5]}'
    assert config_hash(config) == hashlib.sha256(canonical.encode()).hexdigest()[:16]
    assert config_hash(dict(reversed(list(config.items())))) == config_hash(config)


def test_cli_errors(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["report", "--every-file", "--results", str(tmp_path), "--out", str(tmp_path / "out")])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert f"pb-bench report: error: no result files in '{tmp_path}'" in err
    path, _ = _one_cell(tmp_path)
    path.write_text("[]")
    with pytest.raises(SystemExit):
        main(["report", "--every-file", "--results", str(tmp_path), "--out", str(tmp_path / "out")])
    assert f"invalid result file '{path}': expected a JSON object" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
    with pytest.raises(SystemExit):
        main(["report", "--every-file", "--results", str(tmp_path / "nowhere"),
              "--out", str(tmp_path / "out")])
    assert "not a directory" in capsys.readouterr().err


@pytest.mark.integration
def test_the_readme_block_gets_figure_4_and_its_table(reported, tmp_path):
    from pb_bench.reporting.report import README_END, README_START

    readme = tmp_path / "README.md"
    readme.write_text(f"# Project\n\n{README_START}\nstale\n{README_END}\n\n## After\n")
    out = tmp_path / "leaderboard"
    report = write_report(reported / "results", out, readme=readme)
    assert report.readme == readme
    text = readme.read_text()
    assert text.startswith(f"# Project\n\n{README_START}\n![Figure 4")
    assert "](leaderboard/figures/fig4.png)" in text and "stale" not in text
    assert text.endswith(f"{README_END}\n\n## After\n")
    line = next(line for line in text.splitlines()
                if line.startswith("| PolicyBoost (default) | paper |"))
    assert line.endswith("(3) |")  # 3 seeds per cell
    # the same table heads Figure 4 in LEADERBOARD.md
    assert line in report.markdown.read_text()
    assert "[`leaderboard/LEADERBOARD.md`](leaderboard/LEADERBOARD.md)" in text
    again = readme.read_bytes()
    write_report(reported / "results", out, readme=readme)
    assert readme.read_bytes() == again
    plain = tmp_path / "OTHER.md"
    plain.write_text("# someone else's README\n")
    assert write_report(reported / "results", out, readme=plain).readme is None
    assert plain.read_text() == "# someone else's README\n"


def test_a_protocol_without_policyboosts_defaults_is_not_judged(tmp_path):
    cells = fx.fixture_cells(seeds=2, iterations=4)
    assert ("C1", "authors") in _claims_of(tmp_path / "as_is", cells)
    # Figure 4 as the paper profile runs it: only the authors' configuration under the
    # authors' protocol, which is no claim's PolicyBoost
    renamed = []
    for cell in cells:
        config = cell["config"]
        if config["protocol"] == "authors":
            config = {**config, "config": "authors", "label": "PolicyBoost (authors)"}
            cell = fx.document(config, cell["evaluations"][-1]["greedy"]["mean"])
        renamed.append(cell)
    verdicts = _claims_of(tmp_path / "renamed", renamed)
    assert {protocol for _, protocol in verdicts} == {"paper"}
    assert verdicts[("C1", "paper")] == "holds"


def _claims_of(results_dir: Path, cells: list[dict]) -> dict[tuple[str, str], str]:
    _write(results_dir, cells)
    return _claims(results_dir)


def test_greedy_ties_are_shown_and_cells_before_the_tie_rule_are_named(tmp_path):
    cells = [c for c in fx.fixture_cells(seeds=2, iterations=4) if c["config"]["figure"] == "fig4"]
    old = next(c for c in cells if c["config"]["env_id"] == fx.ACROBOT
               and c["config"]["label"] == "NPPG (tuned)" and c["config"]["seed"] == 1)
    del old["evaluations"][-1]["greedy"]["tie_fraction"]
    _write(tmp_path, cells)
    results = load_results(tmp_path)
    rows = row_table(results, resamples=200)
    text = leaderboard_markdown(results, rows, evaluate_claims(rows, results, 200), "results",
                                False, 200)
    learners = sum(c["config"]["kind"] == "learner" for c in cells)
    assert f"**Greedy ties.** 1 of the {learners} learner cells were evaluated under the " \
           "first-maximiser rule" in text
    acrobot = text.index("`Acrobot-PB-v0`", text.index("## Figure 4"))
    # One seed of the row without its fraction: the row's mean is not known.
    assert _table_line(text[acrobot:], "NPPG (tuned)")[4] == "–"
    assert _table_line(text[acrobot:], "PolicyBoost (default)")[4] == "5.0%"
    old["evaluations"][-1]["greedy"]["tie_fraction"] = 0.25
    _write(tmp_path, [old])
    results = load_results(tmp_path)
    rows = row_table(results, resamples=200)
    text = leaderboard_markdown(results, rows, evaluate_claims(rows, results, 200), "results",
                                False, 200)
    assert "**Greedy ties.**" not in text
    assert _table_line(text[text.index("`Acrobot-PB-v0`", text.index("## Figure 4")):],
                       "NPPG (tuned)")[4] == "15.0%"


def test_the_smoke_report_opens_by_saying_its_verdicts_mean_nothing(tmp_path):
    _write(tmp_path, [c for c in fx.fixture_cells(seeds=1, iterations=2)
                      if c["config"]["figure"] == "fig4"])
    results = load_results(tmp_path)
    rows = row_table(results, resamples=200)
    verdicts = evaluate_claims(rows, results, 200)
    smoke = leaderboard_markdown(results, rows, verdicts, "results", False, 200, profile="smoke")
    heading, first, *_ = smoke.split("\n\n")
    assert heading == "# PolicyBoost Bench leaderboard"
    assert first.startswith("**A smoke run: its verdicts mean nothing.**")
    assert "1 seed × 2 iterations" in first
    paper = leaderboard_markdown(results, rows, verdicts, "results", False, 200, profile="paper")
    assert "smoke" not in paper
