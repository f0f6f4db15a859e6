"""``pb-bench report``: the result files into ``LEADERBOARD.md`` and ``figures/*.png``.

:func:`write_report` reads every result file under ``results``
(:mod:`pb_bench.reporting.tables`), aggregates each row over its seeds
(:mod:`pb_bench.reporting.aggregate`), judges the paper's claims
(:mod:`pb_bench.reporting.claims`) and draws the figures (:mod:`pb_bench.reporting.figures`)
into ``out``:

- ``LEADERBOARD.md``: the claims' verdicts with their rules and evidence, then per figure
  and env a table: the learner rows (label, protocol, grid value, the final greedy
  score's mean with its 95% CI, the share of its decisions that were ties, IQM, median,
  the final stochastic mean, seeds, budget, env steps and wall time per seed), then the
  reference rows; Figure 4 adds an aggregate across the classic domains (a stratified
  bootstrap over env × seed);
- ``figures/fig1.png`` … ``fig7.png`` for each figure that has results (with
  ``experiments_dir``, a user's directory of figures, each of its figures: a section and
  ``figures/<figure>.png`` titled by its file's ``title``; the claims, the policy maps
  and Ms. Pac-Man are the paper's figures' and appear only beside one of them), and
  ``figures/policies.png`` when Figure 4's learner cells saved their policies, and
  ``figures/pacman.gif`` (:mod:`pb_bench.reporting.animation`) when Figure 7's did.

The report owns those files, ``LEADERBOARD.md`` and the whole ``figures/`` folder, and
nothing else in ``out`` (for the paper profile, ``leaderboard/``, which also holds
``results/``): a figure without results has no PNG, so the folder always matches the
Markdown. A report is all or nothing: it is drawn into a hidden folder
``out/.report-*.tmp`` and swapped in once complete (the old ``figures/`` renamed
aside, the new one renamed into place, then ``LEADERBOARD.md`` replaced, each an atomic
rename), so a report that fails leaves the old one as it was. A reader may find no
``figures/`` for the instant between two renames; a killed report may leave its hidden
folder, which is safe to delete. The README's block is rewritten after the swap. The
same results give the same bytes (no dates, no absolute paths, sorted files, seeded
intervals, deterministic PNGs).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from pb_bench.reporting import stats
from pb_bench.reporting.aggregate import env_sort_key, format_interval, format_number, row_table
from pb_bench.reporting.animation import pacman_gif
from pb_bench.reporting.claims import (
    ALIKE,
    MUCH_WORSE,
    NEAR_OPTIMUM,
    RULES,
    STATEMENTS,
    Verdict,
    evaluate_claims,
)
from pb_bench.reporting.figures import (
    ENV_NAMES,
    METRIC_NAMES,
    TITLES,
    Styles,
    learning_figure,
    policies_figure,
    policy_choices,
)
from pb_bench.reporting.tables import Results, load_results
from pb_bench.results import FIGURES, FORMAT_VERSION, collect, result_path
from pb_bench.running.experiments import expand, figure_names, figure_title
from pb_core.files import check_output_directory, check_output_path, write_atomically

LEADERBOARD_NAME = "LEADERBOARD.md"
FIGURES_DIR = "figures"
POLICIES_NAME = "policies.png"
PACMAN_NAME = "pacman.gif"
STAGING_PREFIX = ".report-"
"""The hidden folder in ``out`` where a report is drawn before it is swapped in."""


@dataclass(frozen=True)
class Report:
    """What :func:`write_report` wrote."""

    markdown: Path
    figures: tuple[Path, ...]
    result_files: int
    readme: Path | None = None
    """The README whose leaderboard block was rewritten, if any."""


def write_report(
    results_dir: str | os.PathLike,
    out_dir: str | os.PathLike,
    resamples: int = stats.DEFAULT_RESAMPLES,
    seed: int = 0,
    profile: str | None = None,
    experiments_dir: str | os.PathLike | None = None,
    readme: str | os.PathLike | None = None,
    progress: Callable[[str], None] | None = None,
) -> Report:
    """Write ``LEADERBOARD.md`` and the figures for the result files in ``results_dir``:
    every one, or with ``profile`` only those of the profile's current cells
    (:func:`pb_bench.running.experiments.expand`), so that a result of a changed configuration or
    of another profile is never mixed in; the report then says how many cells are done.
    With ``readme``, its leaderboard block is rewritten too (:func:`update_readme`).
    ``progress`` is called with one line as each stage starts (``pb-bench report`` prints
    them).

    ``out_dir`` (and ``readme``) are checked before any result is read
    (:func:`pb_core.files.check_output_directory`); an existing ``out_dir`` keeps every
    file but the report's own, which are replaced."""
    out = check_output_directory(out_dir, name="--out")
    if readme is not None:
        check_output_path(readme, overwrite=True, name="README")
    say = progress or (lambda line: None)
    say(f"reading the result files in {results_dir}")
    coverage = None
    if profile is None:
        results = load_results(results_dir)
    else:
        collection = collect(results_dir, expand(profile, None, experiments_dir))
        paths = [result_path(results_dir, document["config"]) for document in collection.results]
        results = load_results(results_dir, paths)
        coverage = (
            f"The {profile} profile: {len(paths)} of {len(paths) + len(collection.missing)} "
            f"cells have results ({len(collection.missing)} not run yet); "
            f"{len(collection.ignored)} other result files in the directory belong to no "
            "current cell (a changed configuration's) and are not read.\n"
        )
    say(f"aggregating the {len(results.cells)} result files' rows over their seeds")
    rows = row_table(results, resamples, seed)
    say("judging the paper's claims")
    verdicts = evaluate_claims(rows, results, resamples, seed)
    styles = Styles(rows)
    titles = report_titles(rows, experiments_dir)
    out.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=out, prefix=STAGING_PREFIX, suffix=".tmp"))
    try:
        figures_dir = staging / FIGURES_DIR
        figures_dir.mkdir()  # a plain mkdir's mode: the folder is renamed into place
        drawn = [figure for figure in titles if (rows["figure"] == figure).any()]
        names = []
        for figure in drawn:
            name = f"{figure}.png"
            say(f"drawing {out / FIGURES_DIR / name} ({drawn.index(figure) + 1} of "
                f"{len(drawn)} figures)")
            learning_figure(figure, rows[rows["figure"] == figure], results, styles,
                            figures_dir / name, resamples, seed, titles[figure])
            names.append(name)
        choices = policy_choices(rows, results)
        if choices:
            say(f"drawing {out / FIGURES_DIR / POLICIES_NAME}")
            policies_figure(choices, results, figures_dir / POLICIES_NAME)
            names.append(POLICIES_NAME)
        say(f"drawing {out / FIGURES_DIR / PACMAN_NAME} if Figure 7 kept a policy")
        pacman_caption = pacman_gif(results, figures_dir / PACMAN_NAME)
        if pacman_caption is not None:
            names.append(PACMAN_NAME)
        say(f"writing {out / LEADERBOARD_NAME}")
        relative = Path(os.path.relpath(Path(results_dir).resolve(), out.resolve())).as_posix()
        text = leaderboard_markdown(
            results, rows, verdicts, relative, bool(choices), resamples, seed, coverage,
            pacman_caption, titles, profile,
        )
        write_atomically(staging / LEADERBOARD_NAME,
                         lambda stream: stream.write(text.encode("utf-8")))
        _swap_in(staging, out)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    updated = readme is not None and update_readme(readme, out, rows)
    return Report(out / LEADERBOARD_NAME, tuple(out / FIGURES_DIR / name for name in names),
                  len(results.cells), Path(readme) if updated else None)


def report_titles(rows: pd.DataFrame, experiments_dir: str | os.PathLike | None = None
                  ) -> dict[str, str]:
    """The report's figures, in order, with their titles: the paper's (:data:`FIGURES`,
    titled :data:`TITLES`), or those of ``experiments_dir`` (a user's figure titled by its
    file's ``title``), then any other figure of the results (titled by its name)."""
    names = FIGURES if experiments_dir is None else figure_names(experiments_dir)
    titles = {figure: TITLES[figure] if figure in TITLES else figure_title(figure, experiments_dir)
              for figure in names}
    titles.update({figure: figure for figure in sorted(set(rows["figure"]) - set(titles))})
    return titles


def _swap_in(staging: Path, out: Path) -> None:
    """Move the report drawn in ``staging`` over the one in ``out``: the old ``figures/``
    is renamed into ``staging`` (which is then deleted), the new one renamed into place,
    then ``LEADERBOARD.md`` replaced; if a rename fails, the old folder is put back."""
    figures, replaced = out / FIGURES_DIR, staging / "replaced"
    if figures.exists():
        os.rename(figures, replaced)
    try:
        os.rename(staging / FIGURES_DIR, figures)
        try:
            os.replace(staging / LEADERBOARD_NAME, out / LEADERBOARD_NAME)
        except BaseException:
            os.rename(figures, staging / FIGURES_DIR)
            raise
    except BaseException:
        if replaced.exists():
            os.rename(replaced, figures)
        raise


README_START = "<!-- leaderboard: the block up to its end marker is written by pb-bench report -->"
README_END = "<!-- /leaderboard -->"


def update_readme(readme: str | os.PathLike, out_dir: str | os.PathLike, rows: pd.DataFrame
                  ) -> bool:
    """Rewrite the block between :data:`README_START` and :data:`README_END` of ``readme``
    with Figure 4 (its PNG and :func:`figure4_summary`, linked relative to the README) and
    a link to ``LEADERBOARD.md``; False (the file untouched) when the README has no such
    block or Figure 4 has no results."""
    path = Path(readme)
    text = path.read_text(encoding="utf-8")
    start, end = text.find(README_START), text.find(README_END)
    glance = figure4_summary(rows)
    if start < 0 or end < start or not glance:
        return False
    out = Path(os.path.relpath(Path(out_dir).resolve(), path.parent.resolve())).as_posix()
    block = (
        f"{README_START}\n![{TITLES['fig4']}]({out}/{FIGURES_DIR}/fig4.png)\n\n{glance}\n"
        f"Every table, the verdicts on the paper's claims and all the figures: "
        f"[`{out}/{LEADERBOARD_NAME}`]({out}/{LEADERBOARD_NAME}).\n"
    )
    updated = text[:start] + block + text[end:]
    if updated != text:
        write_atomically(path, lambda stream: stream.write(updated.encode("utf-8")))
    return True


# ----- the Markdown ----------------------------------------------------------------


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _table(header: list[str], lines: list[list[str]], text_columns: int = 1) -> str:
    """A Markdown table: the first ``text_columns`` left-aligned, the numbers right."""
    rule = ["---" if k < text_columns else "---:" for k in range(len(header))]
    out = ["| " + " | ".join(header) + " |", "| " + " | ".join(rule) + " |"]
    out += ["| " + " | ".join(_cell(v) for v in line) + " |" for line in lines]
    return "\n".join(out)


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.1f} s"
    if seconds < 7200:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.2f} h"


def _steps(steps: float) -> str:
    if steps >= 1e6:
        return f"{steps / 1e6:.2f} M"
    if steps >= 1e4:
        return f"{steps / 1e3:.0f} k"
    return f"{steps:,.0f}"


def _percent(fraction: float) -> str:
    return f"{100 * fraction:.1f}%" if np.isfinite(fraction) else "–"


def _tie_rule_note(cells: pd.DataFrame) -> str | None:
    """The note on learner cells whose greedy evaluation predates the tie rule."""
    learners = cells[cells["kind"] == "learner"]
    old = int(learners["final_tie_fraction"].isna().sum())
    if not old:
        return None
    return (
        f"**Greedy ties.** {old} of the {len(learners)} learner cells were evaluated under the "
        "first-maximiser rule: where several actions shared the maximal preference, their "
        "greedy evaluation took the first one listed, and the share of tied decisions was not "
        "recorded (\"–\" under *greedy ties*). `protocol.md` now breaks such ties uniformly "
        "at random from each evaluation episode's own seed; these cells keep their old "
        "scores until they are run again.\n"
    )


def _metric_text(rows: pd.DataFrame) -> str:
    metric = rows["metric"].iat[0]
    direction = "higher" if rows["higher_is_better"].iat[0] else "lower"
    return f"{METRIC_NAMES.get(metric, metric)}, {direction} is better"


def _env_table(rows: pd.DataFrame) -> str:
    grid = rows["variant_key"].ne("").any()
    header = ["row", "kind", "protocol"]
    if grid:
        header.append(" / ".join(sorted(set(rows["variant_key"]) - {""})))
    header += ["final (greedy) mean [95% CI]", "greedy ties", "IQM", "median", "stochastic",
               "seeds", "iterations × m", "env steps / seed", "wall time / seed"]
    lines = []
    for _, row in rows.iterrows():
        learner = row["kind"] == "learner"
        line = [row["label"], row["kind"], row["protocol"]]
        if grid:
            line.append(row["variant"] or "–")
        line += [
            format_interval(row["mean"], row["ci_low"], row["ci_high"]),
            _percent(row["tie_fraction"]),
            format_number(row["iqm"]),
            format_number(row["median"]),
            format_number(row["stochastic"]),
            str(row["n"]),
            f"{row['iterations']} × {row['n_trajectories']}" if learner else "–",
            _steps(row["env_steps"]),
            _duration(row["wall_time"]),
        ]
        lines.append(line)
    return _table(header, lines, text_columns=4 if grid else 3)


def figure4_summary(rows: pd.DataFrame) -> str:
    """Figure 4 at a glance: a line per row (learners first, by label and protocol, then
    the reference rows), a column per domain of the plain env (no keywords), each cell
    the final greedy steps' mean [95% CI] over its seeds; empty when Figure 4 has no
    results."""
    fig4 = rows[(rows["figure"] == "fig4") & (rows["env_kwargs"] == "")]
    if fig4.empty:
        return ""
    envs = sorted(set(fig4["env_id"]), key=env_sort_key)
    kinds = {"learner": 0, "controller": 1, "optimum": 2}
    names = sorted({(kinds[r["kind"]], r["label"], r["protocol"]) for _, r in fig4.iterrows()})
    lines = []
    for kind, label, protocol in names:
        line = [label, protocol]
        for env in envs:
            match = fig4[(fig4["label"] == label) & (fig4["protocol"] == protocol)
                         & (fig4["env_id"] == env)]
            if match.empty:
                line.append("–")
                continue
            row = match.iloc[0]
            seeds = f" ({row['n']})" if kind == 0 else ""
            line.append(format_interval(row["mean"], row["ci_low"], row["ci_high"]) + seeds
                        if row["n"] > 1 else format_number(row["mean"]))
        lines.append(line)
    header = ["row", "protocol", *[f"{ENV_NAMES.get(env, env)} (seeds)" for env in envs]]
    return (
        "Final greedy steps to the goal (lower is better): mean [95% CI] over the seeds in "
        "brackets; the reference rows are deterministic policies and the computed optimum.\n\n"
        + _table(header, lines, text_columns=2) + "\n"
    )


def _across_domains(rows: pd.DataFrame, results: Results, resamples: int, seed: int) -> str:
    """Figure 4 across the classic domains: each learner row's final steps over the
    optimum's, pooled over env × seed, with the env as the bootstrap's stratum."""
    fig4 = rows[rows["figure"] == "fig4"]
    optimum = {row["env_id"]: row["mean"] for _, row in fig4[fig4["kind"] == "optimum"].iterrows()
               if row["env_kwargs"] == ""}
    if len(optimum) < 2:
        return ""
    cells = results.cells
    learners = fig4[(fig4["kind"] == "learner") & fig4["env_id"].isin(list(optimum))
                    & (fig4["env_kwargs"] == "")]
    lines = []
    for (label, protocol), group in learners.groupby(["label", "protocol"], sort=True):
        if set(group["env_id"]) != set(optimum):
            continue
        part = cells[cells["row"].isin(group["row"])].sort_values(["env_id", "seed"])
        ratios = part["final"].to_numpy() / part["env_id"].map(optimum).to_numpy()
        strata = part["env_id"].to_numpy()
        low, high = stats.bootstrap_ci(ratios, strata=strata, resamples=resamples, seed=seed)
        iqm_low, iqm_high = stats.bootstrap_ci(ratios, "iqm", strata, resamples, seed=seed)
        lines.append((ratios.mean(), [
            label, protocol, f"{ratios.mean():.2f} [{low:.2f}, {high:.2f}]",
            f"{stats.iqm(ratios):.2f} [{iqm_low:.2f}, {iqm_high:.2f}]", str(len(ratios)),
        ]))
    if not lines:
        return ""
    lines.sort(key=lambda item: (item[0], item[1][0], item[1][1]))
    envs = ", ".join(ENV_NAMES.get(env, env) for env in sorted(optimum, key=env_sort_key))
    return (
        f"### Across the classic domains ({envs})\n\n"
        "Final greedy steps divided by the optimum's (1.00 = optimal, lower is better), "
        "pooled over domains × seeds; 95% CIs from the bootstrap stratified by domain (each "
        "resample keeps every domain's number of seeds). Rows measured on every domain.\n\n"
        + _table(["row", "protocol", "steps / optimum: mean [95% CI]", "IQM [95% CI]",
                  "runs"], [line for _, line in lines], text_columns=2)
        + "\n"
    )


def leaderboard_markdown(
    results: Results,
    rows: pd.DataFrame,
    verdicts: list[Verdict],
    results_path: str,
    policies: bool,
    resamples: int = stats.DEFAULT_RESAMPLES,
    seed: int = 0,
    coverage: str | None = None,
    pacman: str | None = None,
    titles: dict[str, str] | None = None,
    profile: str | None = None,
) -> str:
    """The text of ``LEADERBOARD.md`` (module docstring); ``coverage`` says how many of a
    profile's cells are done, ``pacman`` is the caption of ``figures/pacman.gif``,
    ``titles`` the figures shown (:func:`report_titles`, by default the paper's). The
    paper's claims, the policies and Ms. Pac-Man are sections of a report that shows a
    paper's figure (a report of a user's own figures only has none of them). A report of
    the smoke ``profile`` opens with :func:`_smoke_warning`."""
    titles = report_titles(rows) if titles is None else titles
    paper = any(figure in FIGURES for figure in titles)
    cells = results.cells
    versions = ", ".join(sorted(set(cells["package_version"])))
    commits = sorted({c[:12] for c in cells["git_commit"] if isinstance(c, str)})
    parts = [
        "# PolicyBoost Bench leaderboard\n",
        *([_smoke_warning(rows)] if profile == "smoke" else []),
        f"Generated by `pb-bench report` from {len(cells)} result files in `{results_path}/` "
        f"(format version {FORMAT_VERSION}; package {versions}; git "
        f"{', '.join(commits) if commits else 'commit not recorded'}). Regenerating from the "
        "same files gives the same bytes.\n",
        *([coverage] if coverage else []),
        "**How to read it.** A learner's headline score is its greedy evaluation after the "
        "last iteration on the held-out evaluation episodes (`protocol.md`), the same starts "
        "for every row; *stochastic* is the same evaluation of the policy as sampled. Over "
        f"seeds: the mean with its 95% percentile bootstrap CI ({resamples} resamples of the "
        f"seeds, `numpy.random.default_rng({seed})`), the IQM (25% trimmed mean, "
        "`scipy.stats.trim_mean(x, 0.25)`) and the median. Reference rows (controllers, the "
        "computed optimum) are not trained. Learner rows are ranked best first, grid rows "
        "in grid order. *Greedy ties* is the share of the final greedy evaluation's "
        "decisions at which several actions shared the maximal preference (broken uniformly "
        "at random, `protocol.md`). The figures show the training curves (the mean of the m "
        "trajectories sampled at each iteration) and the greedy evaluation curves with their "
        "95% bands.\n",
        *([note] if (note := _tie_rule_note(cells)) else []),
        *([f"## Summary: the classic domains (Figure 4)\n\n{glance}"]
          if (glance := figure4_summary(rows)) else []),
        *([_claims_section(verdicts)] if paper else []),
    ]
    for figure, title in titles.items():
        figure_rows = rows[rows["figure"] == figure]
        parts.append(f"## {title}\n")
        if figure_rows.empty:
            parts.append("Not measured: no result files for this figure.\n")
            continue
        for (env_id, env_kwargs), env_rows in sorted(
            figure_rows.groupby(["env_id", "env_kwargs"], sort=False),
            key=lambda item: (env_sort_key(item[0][0]), item[0][1]),
        ):
            kwargs = f" ({env_kwargs})" if env_kwargs else ""
            parts.append(f"### {ENV_NAMES.get(env_id, env_id)} — `{env_id}`{kwargs}\n")
            parts.append(f"Final score: {_metric_text(env_rows)}.\n")
            parts.append(_env_table(env_rows) + "\n")
        if figure == "fig4":
            aggregate = _across_domains(rows, results, resamples, seed)
            if aggregate:
                parts.append(aggregate)
        parts.append(f"![{title}]({FIGURES_DIR}/{figure}.png)\n")
    if paper:
        parts += _paper_sections(policies, pacman)
    parts.append(_cells_section(rows, results, titles))
    return "\n".join(parts)


def _paper_sections(policies: bool, pacman: str | None) -> list[str]:
    """The sections of Figure 4's policy maps and Figure 7's game."""
    parts = ["## Policies\n"]
    if policies:
        parts.append(
            "The greedy action over the state plane of each Figure 4 learner's final policy "
            "on Corridor World (position) and Mountain Car (position × velocity), from the "
            "seed with the median final score among those whose policy was kept, under the "
            "optimum's: the nearer exit on Corridor World, and on Mountain Car a value "
            "iteration of the steps to the goal on a grid (`pb_bench/reporting/optimal_policy.py`; "
            "white where several actions reach the goal in the same number of steps).\n\n"
            f"![The greedy action maps]({FIGURES_DIR}/{POLICIES_NAME})\n"
        )
    else:
        parts.append(
            "Not drawn: no Figure 4 learner cell on Corridor World or Mountain Car saved its "
            "policy (`policy_file` in its result file; the figure's `save_policies`).\n"
        )
    parts.append("## Ms. Pac-Man\n")
    if pacman:
        parts.append(f"{pacman}\n\n![Ms. Pac-Man's first level]({FIGURES_DIR}/{PACMAN_NAME})\n")
    else:
        parts.append("Not drawn: no Figure 7 learner cell kept its policy.\n")
    return parts


def _smoke_warning(rows: pd.DataFrame) -> str:
    """The smoke report's first line: its learner rows' seeds × iterations, too few for a
    verdict to mean anything."""
    learners = rows[rows["kind"] == "learner"]

    def counted(values: pd.Series, unit: str) -> str:
        numbers = sorted(set(int(v) for v in values))
        return f"{'/'.join(map(str, numbers)) or 0} {unit}{'' if numbers == [1] else 's'}"

    return (
        "**A smoke run: its verdicts mean nothing.** This is the smoke profile's report, "
        f"{counted(learners['n'], 'seed')} × {counted(learners['iterations'], 'iteration')} "
        "per learner row: it shows that the pipeline runs end to end, not how the learners "
        "compare; the paper profile's report is the one to read.\n"
    )


def _claims_section(verdicts: list[Verdict]) -> str:
    lines = [[v.claim, STATEMENTS[v.claim], v.protocol, f"**{v.verdict}**", v.evidence or "–"]
             for v in verdicts]
    rules = "\n".join(f"- **{claim}**: {rule}" for claim, rule in RULES.items())
    return (
        "## The paper's claims\n\n"
        + _table(["claim", "statement", "protocol", "verdict", "evidence (mean [95% CI])"],
                 lines, text_columns=5)
        + "\n\n**Rules.** Thresholds fixed from the claims' wording, not from the results: "
        f"*near the optimum* = at most {NEAR_OPTIMUM}× its steps; *alike* = the worst mean at "
        f"most {ALIKE}× the best; *worse* = more than {ALIKE}×; *much worse* = more than "
        f"{MUCH_WORSE}×; *ahead*, *below*, *higher* = 95% CIs over seeds that do not overlap; "
        "a change *improves* when its CI is above 0. PolicyBoost is its `default` "
        "configuration; NPPG its `tuned` one; a claim whose rows have no result files is "
        "*not measured*.\n\n" + rules + "\n"
    )


def _cells_section(rows: pd.DataFrame, results: Results, titles: dict[str, str]) -> str:
    cells = results.cells
    lines = []
    for figure in titles:
        part = rows[rows["figure"] == figure]
        if part.empty:
            lines.append([figure, "0", "0", "0", "–"])
            continue
        learners = part[part["kind"] == "learner"]
        seeds = sorted(set(learners["n"])) if not learners.empty else []
        copied = cells[(cells["figure"] == figure)]["reused_from"].map(
            lambda source: isinstance(source, str)).sum()
        lines.append([figure, str(len(part)), str(int(part["n"].sum())), str(int(copied)),
                      "/".join(map(str, seeds)) if seeds else "–"])
    total = int(np.sum(rows["n"]))
    return ("## Cells\n\nA cell *copied* is the same run as a cell of another figure, run "
            "once (`pb_bench/running/reuse.py`: its numbers, with `reused_from` naming the "
            "source).\n\n"
            + _table(["figure", "rows", "cells", "copied", "seeds per learner row"], lines)
            + f"\n\n{total} cells in all.\n")
