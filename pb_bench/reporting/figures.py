"""The leaderboard's seaborn figures: ``fig1.png`` … ``fig7.png`` and ``policies.png``.

A figure has one column of panels per env and one row per curve: Figure 5's normalised
expected reward first where it was recorded, then the training curve (the mean headline
metric of the m trajectories sampled at each iteration, what the paper plots), then the
greedy evaluation curve (the held-out starts, whose last point is the headline score).
Each learner row is its mean over seeds with the 95% bootstrap band of
:func:`pb_bench.reporting.aggregate.curve_band`; the reference rows (controllers, the optimum) are
horizontal lines at their mean score. Steps to goal (20 to 2000) and hovering steps (1 to
6000) are drawn on a log axis spanning the panel's curves and lines, capped at the env's
horizon (its registration's ``max_episode_steps``), with labelled ticks of the 1-2-5 and
1…9 sequences spread over it (:func:`log_axis_ticks`); the iterations' ticks are integers,
and every value label says which way is better (the env's scoring). A learner keeps its
colour and marker in every figure (by learner, configuration and demonstrations; the
colour-blind-safe colours of seaborn's ``colorblind`` palette and Paul Tol's), each
reference line its own colour and dash pattern; Figures 1-3 colour the grid values in
their order; a dashed curve is the authors' protocol.

The files are the same bytes for the same results: Matplotlib's Agg canvas on a
``Figure`` object (no pyplot state), fixed sizes, dpi and rc settings, PNG metadata
without the Software entry (Matplotlib writes no date into a PNG), and every
interval from the seeded bootstrap.
"""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium
import matplotlib as mpl
import numpy as np
import pandas as pd
import seaborn as sns
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import FixedLocator, FuncFormatter, MaxNLocator, NullFormatter

from pb_bench.reporting import optimal_policy, stats
from pb_bench.reporting.aggregate import curve_band, env_sort_key, per_seed_curves, variant_sort_key
from pb_bench.reporting.tables import Results
from pb_core.files import write_atomically
from pb_envs.reference import optimal_steps

DPI = 100
PANEL_SIZE = (4.6, 3.3)
"""Inches per panel."""
PNG_METADATA = {"Software": None}
"""Matplotlib's PNG metadata, less the Software entry (it names Matplotlib's version)."""

TITLES = {
    "fig1": "Figure 1 · PolicyBoost's sensitivity to the learning rate η",
    "fig2": "Figure 2 · PolicyBoost's sensitivity to the tree depth",
    "fig3": "Figure 3 · PolicyBoost's sensitivity to the pool sizes (best/uniform)",
    "fig4": "Figure 4 · The learners on the classic domains",
    "fig5": "Figure 5 · Normalised expected reward of NPPG and PolicyBoost on Mountain Car",
    "fig6": "Figure 6 · Helicopter hovering",
    "fig7": "Figure 7 · Ms. Pac-Man, first level",
}
GRID_TITLES = {"fig1": "learning rate η", "fig2": "tree depth", "fig3": "pools best/uniform"}
ENV_NAMES = {
    "CorridorWorld-PB-v0": "Corridor World",
    "MountainCar-PB-v0": "Mountain Car",
    "Acrobot-PB-v0": "Acrobot",
    "HelicopterHover-PB-v0": "Helicopter hovering",
    "PacMan-PB-v0": "Ms. Pac-Man",
}
METRIC_NAMES = {
    "steps_to_goal": "steps to goal",
    "hovering_steps": "hovering steps",
    "game_score": "game score (points)",
    "score": "game score (points)",
}
LOG_METRICS = ("steps_to_goal", "hovering_steps")
PANELS = {
    "expected_reward": "normalised expected reward",
    "training": "training: the m sampled trajectories",
    "evaluation": "greedy evaluation: held-out starts",
}

LEARNER_COLOURS = {
    ("policyboost", "default", False): "#0173b2",
    ("policyboost", None, False): "#0173b2",
    ("policyboost", "paper", False): "#56b4e9",
    ("policyboost", "authors", False): "#332288",
    ("policyboost", "default", True): "#cc78bc",
    ("policyboost", None, True): "#cc78bc",
    ("policyboost", "action_features", False): "#17becf",
    ("policyboost", "action_features", True): "#d55e00",
    ("nppg", "tuned", False): "#de8f05",
    ("nppg", None, False): "#de8f05",
    ("nppg", "authors", False): "#9c5b00",
    ("reinforce", None, False): "#029e73",
    ("reinforce", "tuned", False): "#029e73",
    ("sarsa", None, False): "#7b3294",
    ("sarsa", "tuned", False): "#7b3294",
    ("lspi", None, False): "#ca9161",
}
"""The colour of each known learner row (learner, configuration, demonstrations)."""
LEARNER_MARKERS = {("policyboost", "paper", False): "s", ("policyboost", "authors", False): "^"}
"""The marker of a learner row where its colour alone is close to another's (the three
PolicyBoost blues: the default's circle, the paper's square, the authors' triangle); every
other row has :data:`DEFAULT_MARKER`."""
DEFAULT_MARKER = "o"
TRAINING_MARKERS = 10
"""About how many markers a training curve carries (one per evaluation on the greedy one)."""
SPARE_COLOURS = ("#fbafe4", "#949494", "#8172b3", "#64b5cd", "#937860", "#ece133", "#4c72b0")
"""Colours for other learner rows, in sorted order of their keys."""
OPTIMUM_STYLE = ("#000000", (0, (6, 3)))
CONTROLLER_STYLES = (
    ("#949494", (0, (1, 1.5))), ("#882255", (0, (6, 2, 1, 2))), ("#5a5a5a", (0, (3, 2))),
    ("#882255", (0, (12, 3))), ("#117733", (0, (5, 1.5, 1, 1.5, 1, 1.5))),
    ("#999933", (0, (2, 1, 2, 1, 8, 1))),
)
"""One line per reference controller of a report (there are six: random, greedy, hover,
nearer-exit, starter, velocity-sign, in that order), so that no two share a style, and the
lines that share a figure (Figure 4's random, nearer-exit, velocity-sign and the optimum;
Figure 7's random, greedy and starter) differ in colour or dash pattern and stand out
from the learners' colours: Paul Tol's wine, green and olive, greys, the optimum black."""
PROTOCOL_DASHES = {"paper": "-", "authors": (0, (4, 2))}
SEABORN_DASHES = {"paper": "", "authors": (4, 2)}
"""The same dashes in seaborn's spelling."""
LEFT, NONE, RIGHT = "#0173b2", "#d9d9d9", "#de8f05"
ACTION_COLOURS = {"CorridorWorld-PB-v0": (LEFT, RIGHT), "MountainCar-PB-v0": (LEFT, NONE, RIGHT)}
"""Each env's actions in order: Corridor World steps left, right; Mountain Car pushes
left, not at all, right."""
SEVERAL_OPTIMAL = "#ffffff"
"""The optimum's map where several actions are optimal
(:data:`pb_bench.reporting.optimal_policy.SEVERAL`)."""
ACTION_LEGEND = (("left (step or push)", LEFT), ("no push (Mountain Car)", NONE),
                 ("right (step or push)", RIGHT), ("several optimal (optimum)", SEVERAL_OPTIMAL))
POLICY_GRIDS = {
    "CorridorWorld-PB-v0": ((0.0, 10.0, 400),),
    "MountainCar-PB-v0": ((-1.2, 0.6, 240), (-0.07, 0.07, 160)),
}
"""The state plane each policy map covers: (low, high, points) per observation dimension."""


def _rc() -> dict[str, Any]:
    return {
        **sns.axes_style("whitegrid"),
        **sns.plotting_context("notebook", font_scale=0.85),
        "font.family": "DejaVu Sans",
        "axes.titlesize": 10.5,
        "figure.titlesize": 13,
    }


def save_png(figure: Figure, path: str | os.PathLike) -> None:
    """Write ``figure`` as a PNG, atomically, with the fixed dpi and metadata."""
    FigureCanvasAgg(figure)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=DPI, metadata=PNG_METADATA)
    write_atomically(path, lambda stream: stream.write(buffer.getvalue()))


def _key(row: pd.Series) -> tuple[str, str | None, bool]:
    config = row["config"] if isinstance(row["config"], str) else None
    return (str(row["learner"]), config, isinstance(row["demonstrations"], str))


class Styles:
    """The colour and line of every row of one report, the same in every figure."""

    def __init__(self, rows: pd.DataFrame) -> None:
        learners = rows[rows["kind"] == "learner"]
        keys = sorted({_key(row) for _, row in learners.iterrows()} - set(LEARNER_COLOURS),
                      key=lambda k: (k[0], k[1] or "", k[2]))
        self.learner = dict(LEARNER_COLOURS)
        self.learner.update({k: SPARE_COLOURS[i % len(SPARE_COLOURS)] for i, k in
                             enumerate(keys)})
        controllers = sorted({str(c) for c in rows["controller"] if isinstance(c, str)},
                             key=lambda name: (name != "random", name))
        self.controller = {name: CONTROLLER_STYLES[i % len(CONTROLLER_STYLES)]
                           for i, name in enumerate(controllers)}

    def colour(self, row: pd.Series) -> str:
        return self.learner[_key(row)]

    @staticmethod
    def marker(row: pd.Series) -> str:
        return LEARNER_MARKERS.get(_key(row), DEFAULT_MARKER)

    def order(self, row: pd.Series) -> tuple[Any, ...]:
        """Where a learner row comes in a legend: the known learners in
        :data:`LEARNER_COLOURS` order, then the others; grid rows in grid order."""
        return (list(self.learner).index(_key(row)), row["label"],
                variant_sort_key(row["variant_values"]), row["protocol"])

    def reference(self, row: pd.Series) -> tuple[str, Any]:
        if row["kind"] == "optimum":
            return OPTIMUM_STYLE
        return self.controller[str(row["controller"])]


TICK_PRIORITY = (1.0, 2.0, 5.0, 3.0, 4.0, 1.5, 2.5, 6.0, 7.0, 8.0, 9.0)
"""The mantissas of a log axis's candidate ticks, the rounder first."""
TICKS_PER_AXIS = 9
"""Two labelled ticks of a log axis are at least 1/``TICKS_PER_AXIS`` of its span apart
(or :data:`TICK_GAP_DECADES`, if less)."""
TICK_GAP_DECADES = 0.3
"""The widest gap asked between two labelled ticks: a span of several decades keeps the
1-2-5 sequence."""
LOG_MARGIN = 1.06
"""The factor a log axis leaves below and above its values."""


def log_axis_ticks(values: Sequence[float], cap: float | None = None
                   ) -> tuple[float, float, list[float]]:
    """The limits and labelled ticks of a log axis over the positive ``values``: from the
    1-2-5 tick at or below the smallest (labelled, so a label sits under every line) to
    the largest times :data:`LOG_MARGIN`, the top capped at ``cap`` times the margin (the
    env's horizon: nothing scores beyond it); then the ticks in the limits, taken in
    :data:`TICK_PRIORITY` order (1, 2, 5, then 3, 4, …), each kept when it is far enough
    from those kept (:data:`TICKS_PER_AXIS`), so that a narrow band of values gets labels
    of its own (20, 25, 30) and a wide one the 1-2-5 sequence."""
    low, high = float(min(values)), float(max(values))
    if not 0 < low <= high:
        raise ValueError(f"log axis values {low}..{high}: expected positive numbers")
    if cap is not None:
        high = min(high, float(cap))
    decades = range(int(np.floor(np.log10(low))) - 1, int(np.ceil(np.log10(high))) + 1)
    candidates = [m * 10.0 ** d for m in TICK_PRIORITY for d in decades]
    bottom = max(c for c in candidates[:3 * len(decades)] if c <= low * (1 + 1e-9))
    low = min(low / LOG_MARGIN, bottom)
    high = high * LOG_MARGIN
    gap = min(np.log10(high / low) / TICKS_PER_AXIS, TICK_GAP_DECADES)
    ticks = [bottom]
    for candidate in candidates:
        if low <= candidate <= high and all(
                abs(np.log10(candidate / tick)) >= gap * (1 - 1e-9) for tick in ticks):
            ticks.append(candidate)
    return low, high, sorted(ticks)


def _log_axis(axis: Any, values: Sequence[float], cap: float | None) -> None:
    low, high, ticks = log_axis_ticks(values, cap)
    axis.set_yscale("log")
    axis.set_ylim(low, high)
    axis.yaxis.set_major_locator(FixedLocator(ticks))
    axis.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    axis.yaxis.set_minor_formatter(NullFormatter())


def horizon(env_id: str) -> int | None:
    """The most steps an episode of ``env_id`` can take, from its registration."""
    return gymnasium.spec(env_id).max_episode_steps


def _panels(rows: pd.DataFrame, results: Results) -> list[str]:
    learners = rows[rows["kind"] == "learner"]
    panels = []
    if results.expected_reward["row"].isin(learners["row"]).any():
        panels.append("expected_reward")
    if not learners.empty:
        panels += ["training", "evaluation"]
    return panels or ["evaluation"]


def learning_figure(figure_name: str, rows: pd.DataFrame, results: Results, styles: Styles,
                    path: str | os.PathLike, resamples: int = stats.DEFAULT_RESAMPLES,
                    seed: int = 0, title: str | None = None) -> None:
    """Figure ``figure_name`` (module docstring) from its leaderboard rows, as a PNG, titled
    ``title`` (default: the paper's figure's, :data:`TITLES`)."""
    with mpl.rc_context(_rc()):
        save_png(draw_learning_figure(figure_name, rows, results, styles, resamples, seed,
                                      title), path)


def draw_learning_figure(figure_name: str, rows: pd.DataFrame, results: Results,
                         styles: Styles, resamples: int = stats.DEFAULT_RESAMPLES,
                         seed: int = 0, title: str | None = None) -> Figure:
    """The figure :func:`learning_figure` saves."""
    envs = sorted({(env, kw) for env, kw in zip(rows["env_id"], rows["env_kwargs"], strict=True)},
                  key=lambda e: (env_sort_key(e[0]), e[1]))
    panels = _panels(rows, results)
    one_env = len(envs) == 1
    shape = (1, len(panels)) if one_env else (len(panels), len(envs))
    grid = figure_name in GRID_TITLES
    hues = _grid_hues(rows) if grid else {}
    with mpl.rc_context(_rc()):
        figure = Figure(figsize=(PANEL_SIZE[0] * shape[1] + 2.6, PANEL_SIZE[1] * shape[0] + 0.8),
                        layout="constrained")
        axes = np.asarray(figure.subplots(*shape, squeeze=False))
        legend: dict[str, dict[str, Any]] = {"learners": {}, "protocols": {}, "references": {}}
        protocols = len(set(rows.loc[rows["kind"] == "learner", "protocol"])) > 1
        for e, (env_id, env_kwargs) in enumerate(envs):
            env_rows = rows[(rows["env_id"] == env_id) & (rows["env_kwargs"] == env_kwargs)]
            for p, panel in enumerate(panels):
                axis = axes[0, p] if one_env else axes[p, e]
                _draw_panel(axis, panel, env_rows, results, styles, hues, legend, protocols,
                            resamples, seed)
                name = ENV_NAMES.get(env_id, env_id)
                if sum(env == env_id for env, _ in envs) > 1 and env_kwargs:
                    name += f" ({env_kwargs})"
                axis.set_title(f"{name} · {PANELS[panel]}")
                last_row = one_env or p == len(panels) - 1
                axis.set_xlabel(_x_label(env_rows) if last_row else "")
        figure.suptitle(f"{title or TITLES[figure_name]}\n{caption(rows)}", fontsize=11.5)
        protocol_entries = dict(sorted(legend["protocols"].items(), reverse=True))
        entries = {**legend["learners"], **protocol_entries, **legend["references"]}
        figure.legend(
            list(entries.values()), list(entries), loc="outside right center",
            title=GRID_TITLES.get(figure_name), frameon=False, fontsize=9,
            handlelength=4.0,  # long enough to tell the reference lines' dash patterns apart
        )
    return figure


def caption(rows: pd.DataFrame) -> str:
    """A learning figure's second title line: what its curves and lines are."""
    seeds = sorted(set(rows.loc[rows["kind"] == "learner", "n"]))
    if seeds == [1]:
        learners = "learners: one seed each, so no band"
    else:
        learners = (f"learners: mean over {'/'.join(str(n) for n in seeds) or 0} seeds with "
                    "its 95% bootstrap band")
    return f"{learners}; horizontal lines: reference rows"


def _grid_hues(rows: pd.DataFrame) -> dict[str, str]:
    """Figures 1-3: a colour per grid value (and label, if several), in grid order."""
    learners = rows[rows["kind"] == "learner"]
    several = learners["label"].nunique() > 1
    keys = sorted({(variant_sort_key(v), label, text) for v, label, text in zip(
        learners["variant_values"], learners["label"], learners["variant"], strict=True)})
    names = [f"{label} {text}" if several else text for _, label, text in keys]
    names = list(dict.fromkeys(names))
    palette = sns.color_palette("viridis", len(names) + 1)[: len(names)]
    return {name: mpl.colors.to_hex(colour) for name, colour in zip(names, palette, strict=True)}


def _hue_name(row: pd.Series, hues: dict[str, str]) -> str:
    return row["variant"] if row["variant"] in hues else f"{row['label']} {row['variant']}"


def _x_label(rows: pd.DataFrame) -> str:
    m = sorted(set(rows.loc[rows["kind"] == "learner", "n_trajectories"]))
    if len(m) == 1:
        return f"iteration (m = {m[0]} trajectories each)"
    return "iteration"


def _draw_panel(axis: Any, panel: str, rows: pd.DataFrame, results: Results, styles: Styles,
                hues: dict[str, str], legend: dict[str, dict[str, Any]], protocols: bool,
                resamples: int, seed: int) -> None:
    """One panel's curves; ``legend`` gathers the entries of the figure's legend, with
    the protocol named when the figure has several."""
    frame, value = {
        "expected_reward": (results.expected_reward, "value"),
        "training": (results.training, "value"),
        "evaluation": (results.evaluations, "greedy"),
    }[panel]
    values: list[float] = []
    bands, colours, markers = [], {}, {}
    learners = [row for _, row in rows[rows["kind"] == "learner"].iterrows()]
    for row in sorted(learners, key=styles.order):
        if not frame["row"].eq(row["row"]).any():
            continue
        band = curve_band(per_seed_curves(frame, row["row"], value), resamples, seed)
        name = _hue_name(row, hues) if hues else row["label"]
        colours[name] = hues[name] if hues else styles.colour(row)
        bands.append(band.assign(name=name, protocol=row["protocol"]))
        axis.fill_between(band["iteration"], band["low"], band["high"], color=colours[name],
                          alpha=0.18, linewidth=0)
        marker = styles.marker(row)
        markers[name] = marker
        legend["learners"].setdefault(name, Line2D([], [], color=colours[name], linewidth=1.6,
                                                   marker=marker, markersize=4.5))
        if protocols:
            legend["protocols"].setdefault(
                f"{row['protocol']} protocol",
                Line2D([], [], color="#555555", linestyle=PROTOCOL_DASHES[row["protocol"]],
                       linewidth=1.6))
        values += [*band["low"], *band["high"]]
    if bands:
        sns.lineplot(data=pd.concat(bands, ignore_index=True), x="iteration", y="mean",
                     hue="name", hue_order=list(colours), palette=colours, style="protocol",
                     dashes=SEABORN_DASHES, ax=axis, linewidth=1.6, estimator=None,
                     errorbar=None, legend=False)
        for band in bands:
            name = band["name"].iat[0]
            every = 1 if panel == "evaluation" else max(1, len(band) // TRAINING_MARKERS)
            axis.plot(band["iteration"], band["mean"], linestyle="none", marker=markers[name],
                      markevery=every, color=colours[name], markersize=4.0,
                      markeredgewidth=0)
    if panel != "expected_reward":
        for _, row in rows[rows["kind"] != "learner"].iterrows():
            colour, dashes = styles.reference(row)
            axis.axhline(row["mean"], color=colour, linestyle=dashes, linewidth=1.5)
            name = row["label"] + (" (controller)" if row["kind"] == "controller" else "")
            legend["references"].setdefault(
                name, Line2D([], [], color=colour, linestyle=dashes, linewidth=1.5))
            values.append(row["mean"])
    metric = rows["metric"].iat[0]
    axis.xaxis.set_major_locator(MaxNLocator(integer=True, steps=[1, 2, 5, 10], min_n_ticks=1))
    if panel == "expected_reward":
        axis.set_ylabel("Σ R(τ)p(τ) / Σ p(τ), higher is better\n(R: T-step average reward)")
    else:
        name = METRIC_NAMES.get(metric, metric.replace("_", " "))
        better = "higher" if rows["higher_is_better"].iat[0] else "lower"
        if metric in LOG_METRICS and values and min(values) > 0:
            _log_axis(axis, values, horizon(rows["env_id"].iat[0]))
            name += ", log scale"
        axis.set_ylabel(f"{name} ({better} is better)")
    axis.margins(x=0.02)


# ----- the greedy action maps --------------------------------------------------------


def policy_choices(rows: pd.DataFrame, results: Results) -> list[tuple[pd.Series, pd.Series]]:
    """Figure 4's learner rows on Corridor World and Mountain Car whose cells saved their
    policy, each with its median cell: the (lower) median final score among the seeds with
    a policy file (ties by seed), with how many seeds kept one (``kept``) of the row's
    ``seeds``."""
    cells = results.cells
    chosen = []
    learners = rows[(rows["figure"] == "fig4") & (rows["kind"] == "learner")
                    & rows["env_id"].isin(list(POLICY_GRIDS))]
    for _, row in learners.iterrows():
        saved = cells[(cells["row"] == row["row"]) & cells["policy_file"].map(
            lambda f: isinstance(f, str))]
        if saved.empty:
            continue
        ordered = saved.sort_values(["final", "seed"], ascending=[not row["higher_is_better"],
                                                                  True])
        median = ordered.iloc[(len(ordered) - 1) // 2].copy()
        median["kept"], median["seeds"] = len(saved), int((cells["row"] == row["row"]).sum())
        chosen.append((row, median))
    return chosen


def _policy_path(results: Results, cell: pd.Series) -> Path:
    """A cell's ``policy_file``, relative to the results directory (:mod:`pb_bench.results`)."""
    return results.root / cell["policy_file"]


MAP_TIE_SEED = 0
"""The seed of the generator that breaks the greedy maps' ties."""


def greedy_map(act: Any, env_id: str) -> tuple[np.ndarray, Sequence[tuple[float, float]]]:
    """The greedy action ``act(states, deterministic=True, rng=...)`` over
    :data:`POLICY_GRIDS` ``[env_id]``: an array (velocity × position for Mountain Car,
    1 × position for Corridor World) and the extents. Ties between actions of maximal
    preference are broken (``protocol.md``) by :data:`MAP_TIE_SEED`'s generator, row by
    row in grid order, so a policy always gets the same map."""
    axes = [np.linspace(low, high, points) for low, high, points in POLICY_GRIDS[env_id]]
    mesh = np.meshgrid(*axes, indexing="xy")
    states = np.stack([m.ravel() for m in mesh], axis=1)
    tie_rng = np.random.default_rng(MAP_TIE_SEED)
    actions = np.asarray(act(states, deterministic=True, rng=tie_rng)).reshape(mesh[0].shape)
    extents = [(low, high) for low, high, _ in POLICY_GRIDS[env_id]]
    return np.atleast_2d(actions), extents


OPTIMUM_LINE = ("Optimum", "")
"""The first line of ``policies.png``."""


def optimum_map(env_id: str) -> tuple[np.ndarray, Sequence[tuple[float, float]], str]:
    """The optimum's greedy map of ``env_id`` and its title, with the steps its policy
    takes from the 200 reference starts next to the stored optimum's."""
    optimum = optimal_steps(env_id)
    actions, extents = greedy_map(
        lambda states, deterministic, rng: optimal_policy.optimal_actions(env_id, states), env_id
    )
    if env_id == "MountainCar-PB-v0":
        grid = optimal_policy.mountain_car_value_iteration()
        steps = optimal_policy.mountain_car_policy_steps(
            optimal_policy.reference_starts(env_id), grid).mean()
        how = (f"value iteration on a {len(grid.positions)} × {len(grid.velocities)} grid: "
               f"{steps:.1f} steps (optimum {optimum['mean']:.1f})")
    else:
        how = f"the nearer exit: {optimum['mean']:.1f} steps, expected"
    return actions, extents, f"{ENV_NAMES[env_id]} · optimum\n{how}"


def policies_figure(choices: list[tuple[pd.Series, pd.Series]], results: Results,
                    path: str | os.PathLike) -> None:
    """Each chosen row's greedy action map, under the optimum's
    (:mod:`pb_bench.reporting.optimal_policy`): one line per learner row, Corridor World's
    positions and Mountain Car's position × velocity plane."""
    import agents

    envs = [env for env in POLICY_GRIDS if any(row["env_id"] == env for row, _ in choices)]
    panels = [(OPTIMUM_LINE, env, *optimum_map(env), (*ACTION_COLOURS[env], SEVERAL_OPTIMAL))
              for env in envs]
    for row, cell in choices:
        policy = agents.load_policy(_policy_path(results, cell))
        kept = "" if cell["kept"] == cell["seeds"] else f" ({cell['kept']} of {cell['seeds']} kept)"
        title = (f"{ENV_NAMES[row['env_id']]} · {row['label']}, {row['protocol']} protocol\n"
                 f"seed {cell['seed']}{kept}: {cell['final']:.1f} steps")
        panels.append(((row["label"], row["protocol"]), row["env_id"],
                       *greedy_map(policy.act, row["env_id"]), title,
                       ACTION_COLOURS[row["env_id"]]))
    names = [OPTIMUM_LINE, *sorted({(row["label"], row["protocol"]) for row, _ in choices})]
    with mpl.rc_context(_rc()):
        figure = Figure(figsize=(5.2 * len(envs) + 0.4, 2.9 * len(names) + 1.3),
                        layout="constrained")
        axes = np.asarray(figure.subplots(len(names), len(envs), squeeze=False))
        for axis in axes.ravel():
            axis.set_axis_off()
        for name, env_id, actions, extents, title, colours in panels:
            axis = axes[names.index(name), envs.index(env_id)]
            # SEVERAL (-1) takes the last colour, after the env's actions
            actions = np.where(actions == optimal_policy.SEVERAL, len(colours) - 1, actions)
            axis.set_axis_on()
            axis.grid(False)
            y_extent = extents[1] if len(extents) > 1 else (0.0, 1.0)
            axis.imshow(actions, origin="lower", aspect="auto", interpolation="nearest",
                        cmap=ListedColormap(colours), vmin=-0.5, vmax=len(colours) - 0.5,
                        extent=(*extents[0], *y_extent))
            axis.set_title(title, fontsize=9.5)
            axis.set_xlabel("position x")
            if len(extents) > 1:
                axis.set_ylabel("velocity ẋ")
            else:
                axis.set_yticks([])
                axis.set_box_aspect(0.12)  # a line of positions, drawn as a strip
        shown = {colour for *_, colours in panels for colour in colours}
        legend = [(name, colour) for name, colour in ACTION_LEGEND if colour in shown]
        figure.legend([Patch(facecolor=colour, edgecolor="#999999") for _, colour in legend],
                      [n for n, _ in legend],
                      loc="outside lower center", ncol=len(legend), frameon=False,
                      title="greedy action")
        figure.suptitle("The greedy action of each learner's final policy (of the seeds whose "
                        "policy was kept, the one with the median final score)", fontsize=12)
        save_png(figure, path)
