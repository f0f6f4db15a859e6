"""pb_bench.reporting.stats against hand-computed values, an exact bootstrap enumeration and its
invariants."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from pb_bench.reporting import stats


@pytest.mark.parametrize(
    ("values", "expected"),
    [
        ([7.0], 7.0),
        ([3.0, 1.0], 2.0),  # n < 4: nothing trimmed
        ([5.0, 1.0, 100.0], 106.0 / 3.0),
        ([4.0, 1.0, 3.0, 2.0], 2.5),  # floor(0.25 * 4) = 1 cut each end: mean of 2, 3
        ([1.0, 2.0, 3.0, 4.0, 100.0], 3.0),  # n = 5: one cut each end, mean of 2, 3, 4
        ([0.0, 1.0, 2.0, 3.0, 4.0, 50.0], 2.5),  # n = 6: mean of 1, 2, 3, 4
        ([-9.0, 1.0, 2.0, 3.0, 4.0, 5.0, 90.0], 3.0),  # n = 7: mean of 1..5
        ([0.0, 0.0, 1.0, 2.0, 3.0, 4.0, 9.0, 9.0], 2.5),  # n = 8: two cut each end
    ],
)
def test_iqm_by_hand(values, expected):
    assert stats.iqm(values) == pytest.approx(expected, rel=1e-12)


def test_iqm_is_scipys_trim_mean():
    trim_mean = pytest.importorskip("scipy.stats").trim_mean
    rng = np.random.default_rng(3)
    for n in range(1, 30):
        values = rng.standard_exponential(n)
        assert stats.iqm(values) == pytest.approx(trim_mean(values, 0.25), rel=1e-12)


def test_mean_and_median_by_hand():
    assert stats.mean([1, 2, 6]) == 3.0
    assert stats.median([1, 2, 6]) == 2.0
    assert stats.median([4, 1, 2, 6]) == 3.0


def test_bootstrap_follows_the_documented_draws():
    # default_rng(0).integers(0, 3, size=(2, 3)) = [[2, 1, 1], [0, 0, 0]]: the resamples
    # of [1, 2, 4] are [4, 2, 2] (mean 8/3) and [1, 1, 1] (mean 1); the 2.5% and 97.5%
    # linear quantiles of [1, 8/3] are 1 + 0.025 * 5/3 and 1 + 0.975 * 5/3.
    np.testing.assert_array_equal(
        np.random.default_rng(0).integers(0, 3, size=(2, 3)), [[2, 1, 1], [0, 0, 0]]
    )
    low, high = stats.bootstrap_ci([1, 2, 4], resamples=2, seed=0)
    assert low == pytest.approx(1 + 0.025 * 5 / 3, rel=1e-12)
    assert high == pytest.approx(1 + 0.975 * 5 / 3, rel=1e-12)


def test_stratified_bootstrap_follows_the_documented_draws():
    # Strata in sorted order: "a" = [1, 2, 4] first, then "b" = [10, 20]. default_rng(7)
    # draws a: [[2, 1, 2], [2, 1, 2], [2, 0, 0]] then b: [[0, 0], [1, 1], [0, 0]], so the
    # pooled resamples are [4, 2, 4, 10, 10] (mean 6), [4, 2, 4, 20, 20] (10) and
    # [4, 1, 1, 10, 10] (5.2); the 25% and 75% quantiles of [5.2, 6, 10] are 5.6 and 8.
    rng = np.random.default_rng(7)
    draws_a, draws_b = rng.integers(0, 3, size=(3, 3)), rng.integers(0, 2, size=(3, 2))
    np.testing.assert_array_equal(draws_a, [[2, 1, 2], [2, 1, 2], [2, 0, 0]])
    np.testing.assert_array_equal(draws_b, [[0, 0], [1, 1], [0, 0]])
    values, strata = [10, 20, 1, 2, 4], ["b", "b", "a", "a", "a"]
    low, high = stats.bootstrap_ci(values, strata=strata, resamples=3, seed=7, confidence=0.5)
    assert (low, high) == (pytest.approx(5.6), pytest.approx(8.0))


def test_bootstrap_matches_the_exact_enumeration():
    # The 27 equally likely resamples of [0, 1, 2]: P(mean = 0) = P(mean = 2) = 1/27 > 2.5%,
    # so the exact 95% interval is [0, 2]; the next atoms (1/3, 5/3) hold 3/27 each.
    values = np.array([0.0, 1.0, 2.0])
    means = [values[list(pick)].mean() for pick in itertools.product(range(3), repeat=3)]
    exact = np.quantile(np.repeat(means, 1000), [0.025, 0.975])
    np.testing.assert_allclose(exact, [0.0, 2.0])
    assert stats.bootstrap_ci(values, resamples=20000, seed=1) == (0.0, 2.0)


def test_strata_keep_their_sizes():
    # Each stratum is constant, so every stratified resample has the same mean: 5.
    values = [0.0, 0.0, 0.0, 10.0, 10.0, 10.0]
    assert stats.bootstrap_ci(values, strata=[0, 0, 0, 1, 1, 1], seed=0) == (5.0, 5.0)
    low, high = stats.bootstrap_ci(values, seed=0)  # one stratum: the pooled values vary
    assert low < 2.0 and high > 8.0


def test_rows_are_resampled_whole():
    # Column 1 is column 0 plus 10 on every row: a row resample moves both together.
    curves = np.array([[0.0, 10.0], [1.0, 11.0], [5.0, 15.0], [2.0, 12.0]])
    low, high = stats.bootstrap_ci(curves, seed=4)
    np.testing.assert_allclose(low[1] - low[0], 10.0)
    np.testing.assert_allclose(high[1] - high[0], 10.0)
    assert (low[0], high[0]) == stats.bootstrap_ci(curves[:, 0], seed=4)


@pytest.mark.parametrize("statistic", stats.STATISTICS)
def test_interval_contains_the_centre_of_symmetric_data(statistic):
    values = np.array([-3.0, -2.0, -1.5, -1.0, 0.0, 1.0, 1.5, 2.0, 3.0])
    low, high = stats.bootstrap_ci(values, statistic=statistic, seed=2)
    assert low < 0.0 < high
    assert low == pytest.approx(-high, abs=0.35)


def test_interval_shrinks_with_n():
    rng = np.random.default_rng(5)
    widths = []
    for n in (10, 100, 1000):
        low, high = stats.bootstrap_ci(rng.normal(size=n), seed=0)
        widths.append(high - low)
    assert widths[0] > 2.5 * widths[1] > 2.5 * 2.5 * widths[2]
    assert widths[0] == pytest.approx(2 * 1.96 / np.sqrt(10), rel=0.5)


def test_reproducible_with_the_seed():
    values = np.random.default_rng(9).normal(size=12)
    assert stats.bootstrap_ci(values, seed=3) == stats.bootstrap_ci(values, seed=3)
    assert stats.bootstrap_ci(values, seed=3) != stats.bootstrap_ci(values, seed=4)


def test_a_single_value_has_a_point_interval():
    assert stats.bootstrap_ci([42.0]) == (42.0, 42.0)
    summary = stats.summarize([42.0])
    assert summary == stats.Summary(1, 42.0, 42.0, 42.0, 42.0, 42.0)


def test_summarize():
    summary = stats.summarize([1.0, 2.0, 3.0, 4.0, 100.0], seed=0)
    assert (summary.n, summary.mean, summary.iqm, summary.median) == (5, 22.0, 3.0, 3.0)
    assert (summary.ci_low, summary.ci_high) == stats.bootstrap_ci(
        [1.0, 2.0, 3.0, 4.0, 100.0], seed=0
    )
    assert summary.ci_low <= summary.mean <= summary.ci_high


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: stats.mean([]), "invalid values: empty, expected at least one number"),
        (lambda: stats.iqm([1.0, np.nan]), "1 NaN or infinite entries (the first at index 1)"),
        (lambda: stats.median([np.inf, 1, np.nan]), "2 NaN or infinite entries"),
        (lambda: stats.bootstrap_ci([]), "empty"),
        (lambda: stats.bootstrap_ci([[1.0, np.nan]]), "the first at index (0, 1)"),
        (lambda: stats.bootstrap_ci(["x"]), "invalid values ['x']: expected an array of numbers"),
        (lambda: stats.iqm([[1.0, 2.0]]), "invalid values of shape (1, 2): expected a 1-D array"),
        (lambda: stats.bootstrap_ci([1.0], resamples=0), "invalid resamples 0"),
        (lambda: stats.bootstrap_ci([1.0], confidence=1.0), "invalid confidence 1.0"),
        (lambda: stats.bootstrap_ci([1.0], seed=-1), "invalid seed -1"),
        (lambda: stats.bootstrap_ci([1.0], statistic="max"), "invalid statistic 'max'"),
        (lambda: stats.bootstrap_ci([1.0, 2.0], strata=[0]), "invalid strata of shape (1,)"),
    ],
)
def test_bad_input_is_one_line_error(call, message):
    with pytest.raises(ValueError) as error:
        call()
    assert message in str(error.value)
    assert "\n" not in str(error.value)
