"""The leaderboard's numbers: each row's final scores and curves aggregated over its
seeds with :mod:`pb_bench.reporting.stats`.

Every interval is the 95% percentile bootstrap of the mean over the row's seeds (one
stratum; ``resamples`` draws from ``numpy.random.default_rng(seed)``, the same seed for
every row, so the same results give the same numbers). A curve's band resamples whole
seeds (a seed's whole curve at once), so the band at each iteration is that of the mean
curve.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from pb_bench.reporting import stats
from pb_bench.reporting.tables import Results

ENV_ORDER = (
    "CorridorWorld-PB-v0", "MountainCar-PB-v0", "Acrobot-PB-v0", "HelicopterHover-PB-v0",
    "PacMan-PB-v0",
)
KIND_ORDER = ("learner", "controller", "optimum")


def env_sort_key(env_id: str) -> tuple[int, str]:
    """The paper's order of the domains; other envs after them, by name."""
    return (ENV_ORDER.index(env_id) if env_id in ENV_ORDER else len(ENV_ORDER), env_id)


def variant_sort_key(values: tuple[Any, ...]) -> tuple[Any, ...]:
    """Grid coordinates in numeric order (text after numbers)."""
    return tuple(
        (0, float(v), "") if isinstance(v, int | float) else (1, 0.0, str(v)) for v in values
    )


def row_table(results: Results, resamples: int = stats.DEFAULT_RESAMPLES, seed: int = 0
              ) -> pd.DataFrame:
    """One row per leaderboard row: its fields, ``n`` seeds, the final greedy score's
    ``mean`` with ``ci_low``/``ci_high``, ``iqm`` and ``median``, the final stochastic
    ``stochastic`` mean, the final greedy evaluation's ``tie_fraction`` (NaN unless every
    seed recorded it), and ``env_steps`` and ``wall_time`` as means per seed."""
    records = []
    for _, cells in results.cells.groupby("row", sort=True):
        cells = cells.sort_values("seed")
        first = cells.iloc[0]
        summary = stats.summarize(cells["final"].to_numpy(), resamples=resamples, seed=seed)
        stochastic = cells["final_stochastic"].to_numpy()
        ties = cells["final_tie_fraction"].to_numpy()
        records.append({
            **{key: first[key] for key in (
                "row", "figure", "env_id", "env_kwargs", "kind", "learner", "config",
                "controller", "label", "protocol", "variant_key", "variant", "variant_values",
                "demonstrations", "iterations", "n_trajectories", "metric", "higher_is_better",
            )},
            "n": summary.n,
            "seeds": tuple(int(s) for s in cells["seed"]),
            "mean": summary.mean,
            "ci_low": summary.ci_low,
            "ci_high": summary.ci_high,
            "iqm": summary.iqm,
            "median": summary.median,
            "stochastic": float(stochastic.mean()) if np.isfinite(stochastic).all() else np.nan,
            "tie_fraction": float(ties.mean()) if np.isfinite(ties).all() else np.nan,
            "env_steps": float(cells["env_steps"].mean()),
            "wall_time": float(cells["wall_time"].mean()),
        })
    table = pd.DataFrame(records)
    order = sorted(
        range(len(table)),
        key=lambda k: (
            table["figure"].iat[k],
            env_sort_key(table["env_id"].iat[k]),
            table["env_kwargs"].iat[k],
            KIND_ORDER.index(table["kind"].iat[k]),
            _rank(table.iloc[k]),
            table["label"].iat[k],
            table["protocol"].iat[k],
        ),
    )
    return table.iloc[order].reset_index(drop=True)


def _rank(row: pd.Series) -> tuple[Any, ...]:
    """Within a table: grid rows in grid order, other rows best first."""
    if row["variant_key"]:
        return variant_sort_key(row["variant_values"])
    return (-row["mean"] if row["higher_is_better"] else row["mean"],)


def per_seed_curves(frame: pd.DataFrame, row: str, value: str = "value") -> pd.DataFrame:
    """A row's curves as a seeds × iterations table (the ``value`` column of ``frame``)."""
    part = frame[frame["row"] == row]
    return part.pivot(index="seed", columns="iteration", values=value).sort_index(axis=0)


def curve_band(curves: pd.DataFrame, resamples: int = stats.DEFAULT_RESAMPLES, seed: int = 0
               ) -> pd.DataFrame:
    """Per iteration (the columns of ``curves``): the mean over seeds and its 95%
    bootstrap band, seeds resampled whole."""
    values = curves.to_numpy(dtype=np.float64)
    low, high = stats.bootstrap_ci(values, resamples=resamples, seed=seed)
    return pd.DataFrame({
        "iteration": curves.columns.to_numpy(),
        "mean": values.mean(axis=0),
        "low": low,
        "high": high,
    })


def format_number(value: float) -> str:
    """A score as the leaderboard prints it: 1,234 / 12.3 / 0.123."""
    if not np.isfinite(value):
        return "–"
    if abs(value) >= 100:
        return f"{value:,.0f}"
    if abs(value) >= 1:
        return f"{value:.1f}"
    return f"{value:.3f}"


def format_interval(mean: float, low: float, high: float) -> str:
    """``mean [low, high]``."""
    return f"{format_number(mean)} [{format_number(low)}, {format_number(high)}]"
