"""The learning figures read as a researcher reads them (pb_bench.reporting.figures): log
axes labelled near the data and capped at the horizon, integer iterations, which way is
better, styles that tell rows apart, the single-seed caption."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest
from matplotlib.colors import to_rgb

from pb_bench.reporting.aggregate import row_table
from pb_bench.reporting.figures import (
    Styles,
    caption,
    draw_learning_figure,
    horizon,
    log_axis_ticks,
)
from pb_bench.reporting.tables import load_results

import report_fixture as fx


def test_a_narrow_band_of_steps_gets_labels_under_and_over_it():
    # Corridor World's greedy panel: the learners at 22-26, the optimum 23.2, random 140
    low, high, ticks = log_axis_ticks([22.0, 23.2, 26.0, 140.0], cap=200)
    assert low <= 20.0 == ticks[0] and 30.0 in ticks and high < 160
    assert all(low <= tick <= high for tick in ticks)


def test_a_wide_range_keeps_the_1_2_5_ticks_and_stops_at_the_horizon():
    low, high, ticks = log_axis_ticks([53.7, 86.1, 10_000.0], cap=2000)
    assert ticks == [50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0]
    assert low == 50.0 and 2000 < high <= 2000 * 1.06
    assert log_axis_ticks([2.0, 6000.0], cap=6000)[2][:4] == [2.0, 5.0, 10.0, 20.0]


def test_a_log_axis_of_a_non_positive_value_is_an_error():
    with pytest.raises(ValueError, match=r"log axis values 0\.0\.\.5\.0: expected positive"):
        log_axis_ticks([0.0, 5.0])


def test_the_horizon_is_the_registration_s():
    assert horizon("MountainCar-PB-v0") == 2000
    assert horizon("CorridorWorld-PB-v0") == 200


def _rows(keys, controllers=()):
    learners = [{"kind": "learner", "learner": learner, "config": config,
                 "demonstrations": "shipped" if demo else None, "controller": None}
                for learner, config, demo in keys]
    references = [{"kind": "controller", "learner": None, "config": None,
                   "demonstrations": None, "controller": name} for name in controllers]
    return pd.DataFrame(learners + references)


def _distance(a: str, b: str) -> float:
    return float(np.abs(np.subtract(to_rgb(a), to_rgb(b))).sum())


def test_the_three_policyboost_rows_differ_in_colour_and_marker():
    keys = [("policyboost", config, False) for config in ("default", "paper", "authors")]
    rows = _rows(keys)
    styles = Styles(rows)
    pairs = itertools.combinations([row for _, row in rows.iterrows()], 2)
    for a, b in pairs:
        assert styles.marker(a) != styles.marker(b), (a["config"], b["config"])
        assert _distance(styles.colour(a), styles.colour(b)) > 0.4, (a["config"], b["config"])


def test_the_reference_lines_sharing_a_figure_differ_in_colour_and_dashes():
    everyone = ["random", "greedy", "hover", "nearer-exit", "starter", "velocity-sign"]
    styles = Styles(_rows([], everyone))
    figure4 = [styles.controller[n] for n in ("random", "nearer-exit", "velocity-sign")]
    figure7 = [styles.controller[n] for n in ("random", "greedy", "starter")]
    for lines in ([*figure4, styles.reference(pd.Series({"kind": "optimum"}))], figure7):
        for (colour_a, dashes_a), (colour_b, dashes_b) in itertools.combinations(lines, 2):
            assert colour_a != colour_b and dashes_a != dashes_b


def test_the_caption_of_one_seed_names_no_mean_and_no_band():
    one = pd.DataFrame({"kind": ["learner", "learner", "optimum"], "n": [1, 1, 1]})
    assert caption(one) == "learners: one seed each, so no band; horizontal lines: reference rows"
    ten = one.assign(n=[10, 10, 1])
    assert caption(ten).startswith("learners: mean over 10 seeds with its 95% bootstrap band")


@pytest.mark.slow  # draws Figure 4: about 2 s
def test_figure_4_s_axes_as_drawn(tmp_path):
    fx.write_fixture(tmp_path, seeds=1, iterations=5)
    results = load_results(tmp_path)
    rows = row_table(results, resamples=100)
    fig4 = rows[rows["figure"] == "fig4"]
    figure = draw_learning_figure("fig4", fig4, results, Styles(rows), resamples=100)
    assert "one seed each" in figure.get_suptitle()
    titles = {axis.get_title(): axis for axis in figure.axes}
    for title, axis in titles.items():
        assert axis.get_yscale() == "log", title
        assert "(lower is better)" in axis.get_ylabel(), title
        low, high = axis.get_ylim()
        ticks = [t for t in axis.get_yticks() if low <= t <= high]
        labels = [axis.yaxis.get_major_formatter()(tick, k) for k, tick in enumerate(ticks)]
        assert len(ticks) >= 3 and all(labels), (title, labels)
        assert all(float(t).is_integer() for t in axis.get_xticks()), title
    corridor = titles["Corridor World · greedy evaluation: held-out starts"]
    low, high = corridor.get_ylim()
    assert high <= 200 * 1.06
    assert min(corridor.get_yticks()) <= fx.OPTIMUM[fx.CORRIDOR]  # a label under the optimum
    for name in ("Mountain Car", "Acrobot"):
        for panel in ("training: the m sampled trajectories", "greedy evaluation: held-out starts"):
            assert titles[f"{name} · {panel}"].get_ylim()[1] <= 2000 * 1.06
