"""Aggregation over seeds (``protocol.md``, "Aggregation"): mean, median, IQM and 95%
stratified percentile-bootstrap confidence intervals, on numpy and one seeded Generator.

rliable does not import with pandas 3, so its two estimators are written here, with its
definitions:

- **IQM**, the interquartile mean, is the 25% trimmed mean of ``scipy.stats.trim_mean(x,
  0.25)`` (what rliable's ``aggregate_iqm`` calls): sort the n values, drop
  ``floor(0.25 n)`` of them at each end, average the rest. No fractional weights: with
  n < 4 nothing is dropped (the IQM is the mean), n = 5, 6, 7 drop one value at each end,
  n = 8 drops two.
- **The stratified percentile bootstrap.** The units resampled are the values' first
  axis (one value, or one row, per seed). With ``strata`` (a label per unit, e.g. the
  env when the units of several envs are pooled), each stratum is resampled on its own,
  with replacement and keeping its size, so every resample holds the same number of
  units of every stratum; without, all units form one stratum. Exactly: one Generator,
  ``numpy.random.default_rng(seed)``; for each stratum in sorted label order it draws
  ``rng.integers(0, n_s, size=(resamples, n_s))``, the positions (in input order) of the
  stratum's units picked by each resample; the statistic is computed on each resample's
  pooled units; the interval is the ``(1 - confidence)/2`` and ``(1 + confidence)/2``
  quantiles of those ``resamples`` statistics (``numpy.quantile``, linear
  interpolation). A 2-D ``values`` of shape (n, k) resamples whole rows (e.g. a seed's
  whole learning curve) and gives an interval per column.

Every bad input (empty, NaN or infinite values, strata of another length, a bad number of
resamples, confidence or seed) is one ``ValueError`` line.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from pb_core.checks import check_choice, check_positive_int, check_seed

DEFAULT_RESAMPLES = 2000
"""Bootstrap resamples unless told otherwise."""

IQM_TRIM = 0.25
"""The proportion cut at each end for the IQM."""


def check_values(values: Any, name: str = "values", ndim: tuple[int, ...] = (1,)) -> np.ndarray:
    """``values`` as a float64 array of one of the dimensions ``ndim``, non-empty and
    finite, or the one-line ``ValueError``."""
    try:
        array = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"invalid {name} {values!r}: expected an array of numbers") from None
    if array.ndim not in ndim:
        dims = " or ".join(f"{d}-D" for d in ndim)
        raise ValueError(f"invalid {name} of shape {array.shape}: expected a {dims} array")
    if array.size == 0:
        raise ValueError(f"invalid {name}: empty, expected at least one number")
    bad = ~np.isfinite(array)
    if bad.any():
        first = tuple(int(i) for i in np.argwhere(bad)[0])
        where = first[0] if len(first) == 1 else first
        raise ValueError(
            f"invalid {name}: {int(bad.sum())} NaN or infinite entries (the first at index "
            f"{where}), expected finite numbers"
        )
    return array


def _iqm_along(array: np.ndarray, axis: int) -> np.ndarray:
    ordered = np.sort(array, axis=axis)
    n = ordered.shape[axis]
    cut = int(IQM_TRIM * n)
    return np.take(ordered, np.arange(cut, n - cut), axis=axis).mean(axis=axis)


_STATISTICS: dict[str, Callable[[np.ndarray, int], np.ndarray]] = {
    "mean": lambda array, axis: array.mean(axis=axis),
    "median": lambda array, axis: np.median(array, axis=axis),
    "iqm": _iqm_along,
}
"""Each statistic over an axis of an array."""

STATISTICS = tuple(_STATISTICS)
"""The statistics a bootstrap interval can be computed for."""


def mean(values: Any) -> float:
    """The mean of a 1-D array of finite numbers."""
    return float(check_values(values).mean())


def median(values: Any) -> float:
    """The median of a 1-D array of finite numbers (the mean of the middle two for even n)."""
    return float(np.median(check_values(values)))


def iqm(values: Any) -> float:
    """The interquartile mean: ``scipy.stats.trim_mean(values, 0.25)`` (module docstring)."""
    return float(_iqm_along(check_values(values), axis=0))


def bootstrap_ci(
    values: Any,
    statistic: str = "mean",
    strata: Any = None,
    resamples: int = DEFAULT_RESAMPLES,
    confidence: float = 0.95,
    seed: int = 0,
) -> tuple[Any, Any]:
    """The ``confidence`` stratified percentile-bootstrap interval of ``statistic``.

    ``values`` is 1-D (one value per unit: the interval is two floats) or 2-D (n units ×
    k columns, whole rows resampled: the interval is two arrays of k). ``strata`` is None
    (one stratum) or one label per unit. The resampling is exactly the module
    docstring's; the same arguments give the same interval.
    """
    array = check_values(values, ndim=(1, 2))
    check_choice("statistic", statistic, STATISTICS)
    resamples = check_positive_int("resamples", resamples)
    confidence = _check_confidence(confidence)
    rng = np.random.default_rng(check_seed(seed))
    picks = [
        members[rng.integers(0, len(members), size=(resamples, len(members)))]
        for members in _strata_members(strata, len(array))
    ]
    resampled = array[np.concatenate(picks, axis=1)]  # (resamples, n, [k])
    statistics = _STATISTICS[statistic](resampled, 1)
    alpha = (1.0 - confidence) / 2.0
    low, high = np.quantile(statistics, [alpha, 1.0 - alpha], axis=0)
    if array.ndim == 1:
        return float(low), float(high)
    return low, high


def _check_confidence(confidence: Any) -> float:
    number = isinstance(confidence, float | int | np.floating) and not isinstance(confidence, bool)
    if not number or not 0.0 < confidence < 1.0:
        raise ValueError(f"invalid confidence {confidence!r}: expected a number > 0 and < 1")
    return float(confidence)


def _strata_members(strata: Any, n: int) -> list[np.ndarray]:
    """The positions of each stratum's units, strata in sorted label order."""
    if strata is None:
        return [np.arange(n)]
    labels = np.asarray(strata)
    if labels.ndim != 1 or len(labels) != n:
        raise ValueError(
            f"invalid strata of shape {labels.shape}: expected one label per value ({n},)"
        )
    return [np.flatnonzero(labels == label) for label in np.unique(labels)]


@dataclass(frozen=True)
class Summary:
    """The aggregate of one leaderboard row over its units (seeds)."""

    n: int
    mean: float
    ci_low: float
    ci_high: float
    iqm: float
    median: float


def summarize(
    values: Any,
    strata: Any = None,
    resamples: int = DEFAULT_RESAMPLES,
    confidence: float = 0.95,
    seed: int = 0,
) -> Summary:
    """Mean with its bootstrap interval (:func:`bootstrap_ci`), IQM and median."""
    array = check_values(values)
    low, high = bootstrap_ci(array, "mean", strata, resamples, confidence, seed)
    return Summary(len(array), float(array.mean()), low, high, iqm(array), median(array))
