"""A verdict on each of the paper's claims C1-C7 (issue 12) from the leaderboard's rows.

Each claim has a rule with fixed thresholds, chosen from the claim's wording before any
result was read and written into the report next to the verdict:

- "near the optimum": a mean final score at most :data:`NEAR_OPTIMUM` (1.2) times the
  optimum's steps;
- "alike" / "not significantly different": the worst of a group's mean final scores at
  most :data:`ALIKE` (1.25) times the best; "worse" (the exceptions of Figures 1-2):
  more than that;
- "much worse" (Figure 3's empty pools): more than :data:`MUCH_WORSE` (1.5) times;
- "beats", "is below", "ends higher", "improves": the two 95% bootstrap intervals over
  seeds do not overlap (for a change over the iterations: its interval is above 0).

The verdict is "holds", "does not hold", or "not measured (cells missing: ...)" when a
row the rule needs has no result files. A claim is judged under each protocol ("paper",
then "authors") in which the claim's figures have a PolicyBoost row with the fixed
defaults (Figure 4 runs only the ``authors`` configuration under the authors' protocol,
so its claims are judged under the paper's). Which row plays
"PolicyBoost": the ``policyboost`` learner in its ``default`` configuration (the fixed
defaults; no named configuration counts as the defaults too), without demonstrations
except in C7; NPPG: its ``tuned`` configuration where there is one; a row of the default
env (no env keywords) first. The
optimum is protocol-free (it is measured on the held-out starts, as every row is).

"Quarter": the first and last ``max(1, T // 4)`` of a curve's T iterations.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from pb_bench.reporting import stats
from pb_bench.reporting.aggregate import format_interval, format_number, per_seed_curves
from pb_bench.reporting.tables import Results
from pb_bench.results import PROTOCOLS

NEAR_OPTIMUM = 1.2
ALIKE = 1.25
MUCH_WORSE = 1.5

CLASSIC = ("CorridorWorld-PB-v0", "MountainCar-PB-v0", "Acrobot-PB-v0")
SENSITIVITY_ENVS = ("MountainCar-PB-v0", "Acrobot-PB-v0")
LEARNING_RATES = (0.01, 0.05, 0.1, 0.5, 1.0, 5.0, 10.0)
LARGE_LEARNING_RATES = (5.0, 10.0)
DEPTHS = (10.0, 50.0, 100.0, 150.0, 200.0)
SHALLOW_DEPTHS = (10.0,)
POOLS = ((0.0, 0.0), (1.0, 10.0), (10.0, 1.0), (10.0, 10.0), (10.0, 100.0))
EMPTY_POOLS = ((0.0, 0.0),)

HOLDS, FAILS = "holds", "does not hold"

STATEMENTS = {
    "C1": "PolicyBoost with fixed defaults converges near the optimum on Corridor World, "
          "Mountain Car and Acrobot.",
    "C2": "It beats NPPG and REINFORCE there.",
    "C3": "It is insensitive to the learning rate except 5 and 10, and to the tree depth "
          "except 10 (Figures 1, 2).",
    "C4": "Pools matter: 0/0 is much worse, the other pool sizes alike (Figure 3).",
    "C5": "NPPG's normalised expected reward does not rank good trajectories, "
          "PolicyBoost's does (Figure 5).",
    "C6": "It improves helicopter hovering without tuning, while NPPG does not (Figure 6).",
    "C7": "Demonstrations make it learn faster and end higher on Ms. Pac-Man (Figure 7).",
}

RULES = {
    "C1": f"PolicyBoost's mean final greedy steps at most {NEAR_OPTIMUM}× the optimum's on "
          "each of the three domains.",
    "C2": "Per domain and baseline, PolicyBoost is *ahead* when its 95% CI of the final "
          "greedy steps lies entirely below the baseline's, *behind* when entirely above, "
          "*level* otherwise; holds if it is ahead of both on Mountain Car and Acrobot and "
          "behind neither on Corridor World (where the paper finds them as good).",
    "C3": f"Per domain (Mountain Car, Acrobot): the other values' mean final steps alike "
          f"(worst at most {ALIKE}× the best), and each excepted value (η 5 and 10, depth 10) "
          f"worse than {ALIKE}× that best; every value of the grid measured.",
    "C4": f"Per domain (Mountain Car, Acrobot): 0/0's mean final steps more than "
          f"{MUCH_WORSE}× the best other pool size's, the others alike (worst at most "
          f"{ALIKE}× the best).",
    "C5": "The normalised expected reward averaged over the last quarter of the iterations, "
          "per seed: NPPG's 95% CI entirely below PolicyBoost's.",
    "C6": "The training curve's change in hovering steps from the first to the last quarter "
          "of the iterations, per seed: PolicyBoost's 95% CI above 0, NPPG's not.",
    "C7": "Against PolicyBoost without demonstrations, PolicyBoost_demo's 95% CI entirely "
          "above for both the final greedy score (ends higher) and the mean training score "
          "over all iterations, the area under the curve (learns faster).",
}


@dataclass(frozen=True)
class Verdict:
    """One claim's verdict under one protocol."""

    claim: str
    protocol: str
    verdict: str
    evidence: str


class _Missing(Exception):
    def __init__(self, missing: list[str]) -> None:
        super().__init__(", ".join(missing))
        self.missing = missing


class _Context:
    """The rows and curves the rules read, for one protocol."""

    def __init__(self, rows: pd.DataFrame, results: Results, protocol: str, resamples: int,
                 seed: int) -> None:
        self.rows, self.results, self.protocol = rows, results, protocol
        self.resamples, self.seed = resamples, seed
        self.missing: list[str] = []

    def find(self, figure: str, env_id: str, learner: str | None, *, kind: str = "learner",
             configs: Sequence[str | None] = (), demonstrations: bool = False,
             variant: tuple[float, ...] | None = None, what: str = "",
             any_protocol: bool = False) -> pd.Series | None:
        """The preferred matching row, or None (and the row is recorded as missing)."""
        rows = self.rows
        match = (rows["figure"] == figure) & (rows["env_id"] == env_id) & (rows["kind"] == kind)
        if not any_protocol:
            match &= rows["protocol"] == self.protocol
        if learner is not None:
            match &= rows["learner"] == learner
        if kind == "learner":
            match &= rows["demonstrations"].notna() == demonstrations
        if variant is not None:
            match &= rows["variant_values"].map(lambda values: _same(values, variant))
        candidates = rows[match]
        names = candidates["config"].map(_name)
        if configs:
            candidates, names = candidates[names.isin(configs)], names[names.isin(configs)]
        if candidates.empty:
            self.missing.append(f"{figure} {env_id} {what or learner or kind}")
            return None
        order = sorted(
            range(len(candidates)),
            key=lambda k: (
                candidates["env_kwargs"].iat[k] != "",
                candidates["protocol"].iat[k] != self.protocol,
                list(configs).index(names.iat[k]) if configs else 0,
                candidates["label"].iat[k],
            ),
        )
        return candidates.iloc[order[0]]

    def policyboost(self, figure: str, env_id: str, **options: Any) -> pd.Series | None:
        return self.find(figure, env_id, "policyboost", configs=("default", None),
                         what=options.pop("what", "PolicyBoost (default)"), **options)

    def nppg(self, figure: str, env_id: str) -> pd.Series | None:
        row = self.find(figure, env_id, "nppg", configs=("tuned",), what="NPPG (tuned)")
        if row is None:
            self.missing.pop()
            row = self.find(figure, env_id, "nppg", what="NPPG")
        return row

    def check(self) -> None:
        if self.missing:
            raise _Missing(self.missing)

    def per_seed(self, row: pd.Series, frame: str, reduce: Callable[[np.ndarray], np.ndarray]
                 ) -> stats.Summary:
        curves = per_seed_curves(getattr(self.results, frame), row["row"]).to_numpy()
        return stats.summarize(reduce(curves), resamples=self.resamples, seed=self.seed)


def _name(value: Any) -> str | None:
    """A text column's value, None where it is missing (pandas shows it as NaN)."""
    return value if isinstance(value, str) else None


def _summary(row: pd.Series) -> stats.Summary:
    return stats.Summary(int(row["n"]), float(row["mean"]), float(row["ci_low"]),
                         float(row["ci_high"]), float(row["iqm"]), float(row["median"]))


def _same(values: tuple[Any, ...], target: tuple[float, ...]) -> bool:
    if len(values) != len(target):
        return False
    return all(
        isinstance(v, int | float) and not isinstance(v, bool) and np.isclose(v, t)
        for v, t in zip(values, target, strict=True)
    )


def _worse(value: float, reference: float, higher_is_better: bool) -> float:
    """How many times worse ``value`` is than ``reference``."""
    bad, good = (reference, value) if higher_is_better else (value, reference)
    if good <= 0:
        return np.inf if bad > good else 1.0
    return bad / good


def _ahead(a: stats.Summary, b: stats.Summary, higher_is_better: bool) -> bool:
    """``a``'s interval entirely on the better side of ``b``'s."""
    return a.ci_low > b.ci_high if higher_is_better else a.ci_high < b.ci_low


def _interval(value: pd.Series | stats.Summary) -> str:
    summary = _summary(value) if isinstance(value, pd.Series) else value
    return format_interval(summary.mean, summary.ci_low, summary.ci_high)


def _quarter(curves: np.ndarray) -> int:
    return max(1, curves.shape[1] // 4)


def _budget(row: pd.Series) -> str:
    return f"{row['n']} seeds, {row['iterations']} iterations × m = {row['n_trajectories']}"


# ----- the rules -------------------------------------------------------------------


def _c1(ctx: _Context) -> tuple[bool, str]:
    found = [(env, ctx.policyboost("fig4", env),
              ctx.find("fig4", env, None, kind="optimum", what="optimum", any_protocol=True))
             for env in CLASSIC]
    ctx.check()
    parts, ok = [], True
    for env, learner, optimum in found:
        ratio = _worse(learner["mean"], optimum["mean"], learner["higher_is_better"])
        ok &= ratio <= NEAR_OPTIMUM
        parts.append(f"{env}: {_interval(learner)} vs optimum "
                     f"{format_number(optimum['mean'])}, {ratio:.2f}×")
    return ok, "; ".join(parts) + f" ({_budget(found[0][1])})"


C2_PHRASES = {"ahead": "ahead of", "behind": "behind", "level": "level with"}
"""How C2's evidence names each outcome before the baseline it is measured against."""


def _c2(ctx: _Context) -> tuple[bool, str]:
    found = [(env, ctx.policyboost("fig4", env), ctx.nppg("fig4", env),
              ctx.find("fig4", env, "reinforce", what="REINFORCE")) for env in CLASSIC]
    ctx.check()
    parts, ok = [], True
    for env, learner, *baselines in found:
        outcomes = []
        for baseline in baselines:
            higher = learner["higher_is_better"]
            if _ahead(_summary(learner), _summary(baseline), higher):
                outcome = "ahead"
            elif _ahead(_summary(baseline), _summary(learner), higher):
                outcome = "behind"
            else:
                outcome = "level"
            ok &= outcome != "behind" if env == CLASSIC[0] else outcome == "ahead"
            outcomes.append(f"{C2_PHRASES[outcome]} {baseline['label']} {_interval(baseline)}")
        parts.append(f"{env}: {_interval(learner)}, " + ", ".join(outcomes))
    return ok, "; ".join(parts)


def _grid_rows(ctx: _Context, figure: str, name: str, grid: Sequence[tuple[float, ...]]
               ) -> dict[str, list[tuple[tuple[float, ...], pd.Series | None]]]:
    """Figures 1-3: PolicyBoost's row of each grid value per domain; the absent values
    are recorded as missing, one entry per figure and domain."""
    found = {}
    for env in SENSITIVITY_ENVS:
        found[env] = [(values, ctx.policyboost(figure, env, variant=values)) for values in grid]
        absent = [_text(values) for values, row in found[env] if row is None]
        del ctx.missing[len(ctx.missing) - len(absent):]
        if absent:
            ctx.missing.append(f"{figure} {env} PolicyBoost {name} {', '.join(absent)}")
    return found


def _grid(figure: str, name: str, found: dict[str, list[tuple[tuple[float, ...], pd.Series]]],
          excepted: Sequence[tuple[float, ...]], excepted_rule: float) -> tuple[bool, list[str]]:
    """The non-excepted values alike, each excepted one worse than ``excepted_rule`` ×
    their best."""
    ok, parts = True, []
    for env, cells in found.items():
        higher = cells[0][1]["higher_is_better"]
        alike = [(values, row) for values, row in cells if values not in excepted]
        means = [row["mean"] for _, row in alike]
        best_k = int(np.argmax(means) if higher else np.argmin(means))
        worst_k = int(np.argmin(means) if higher else np.argmax(means))
        spread = _worse(means[worst_k], means[best_k], higher)
        ok &= spread <= ALIKE
        text = (f"{figure} {env}: {name} ∉ {{{', '.join(_text(v) for v in excepted)}}} within "
                f"{spread:.2f}× (best {format_number(means[best_k])} at "
                f"{_text(alike[best_k][0])}, worst {format_number(means[worst_k])} at "
                f"{_text(alike[worst_k][0])})")
        for values, row in cells:
            if values in excepted:
                ratio = _worse(row["mean"], means[best_k], higher)
                ok &= ratio > excepted_rule
                text += f"; {name} {_text(values)} {format_number(row['mean'])}, {ratio:.2f}×"
        parts.append(text)
    return ok, parts


def _text(values: tuple[float, ...]) -> str:
    return "/".join(f"{v:g}" for v in values)


def _c3(ctx: _Context) -> tuple[bool, str]:
    rates = _grid_rows(ctx, "fig1", "η", [(v,) for v in LEARNING_RATES])
    depths = _grid_rows(ctx, "fig2", "depth", [(v,) for v in DEPTHS])
    ctx.check()
    rates_ok, rates_text = _grid("fig1", "η", rates, [(v,) for v in LARGE_LEARNING_RATES], ALIKE)
    depths_ok, depths_text = _grid("fig2", "depth", depths, [(v,) for v in SHALLOW_DEPTHS], ALIKE)
    return rates_ok and depths_ok, "; ".join(rates_text + depths_text)


def _c4(ctx: _Context) -> tuple[bool, str]:
    pools = _grid_rows(ctx, "fig3", "pools", POOLS)
    ctx.check()
    ok, parts = _grid("fig3", "pools", pools, EMPTY_POOLS, MUCH_WORSE)
    return ok, "; ".join(parts)


def _c5(ctx: _Context) -> tuple[bool, str]:
    env = "MountainCar-PB-v0"
    learner, nppg = ctx.policyboost("fig5", env), ctx.nppg("fig5", env)
    for row in (learner, nppg):
        if row is not None and ctx.results.expected_reward["row"].ne(row["row"]).all():
            ctx.missing.append(f"fig5 {env} {row['label']} expected reward")
    ctx.check()
    late = {}
    parts = []
    for row in (learner, nppg):
        late[row["label"]] = ctx.per_seed(
            row, "expected_reward", lambda c: c[:, -_quarter(c):].mean(axis=1))
        change = ctx.per_seed(
            row, "expected_reward",
            lambda c: c[:, -_quarter(c):].mean(axis=1) - c[:, :_quarter(c)].mean(axis=1))
        parts.append(f"{row['label']}: last quarter {_interval(late[row['label']])}, change "
                     f"from the first quarter {_interval(change)}")
    ok = late[nppg["label"]].ci_high < late[learner["label"]].ci_low
    return ok, "; ".join(parts) + f" ({_budget(learner)})"


def _c6(ctx: _Context) -> tuple[bool, str]:
    env = "HelicopterHover-PB-v0"
    learner, nppg = ctx.policyboost("fig6", env), ctx.nppg("fig6", env)
    ctx.check()
    changes, parts = {}, []
    for row in (learner, nppg):
        sign = 1.0 if row["higher_is_better"] else -1.0
        changes[row["label"]] = ctx.per_seed(
            row, "training",
            lambda c, s=sign: s * (c[:, -_quarter(c):].mean(axis=1)
                                   - c[:, :_quarter(c)].mean(axis=1)))
        parts.append(f"{row['label']}: change {_interval(changes[row['label']])}, final "
                     f"greedy {_interval(row)}")
    ok = changes[learner["label"]].ci_low > 0 and not changes[nppg["label"]].ci_low > 0
    return ok, "; ".join(parts) + f" ({_budget(learner)})"


def _c7(ctx: _Context) -> tuple[bool, str]:
    env = "PacMan-PB-v0"
    plain = ctx.policyboost("fig7", env)
    demo = ctx.policyboost("fig7", env, demonstrations=True, what="PolicyBoost_demo")
    ctx.check()
    higher = demo["higher_is_better"]
    sign = 1.0 if higher else -1.0
    area = {row["label"]: ctx.per_seed(row, "training", lambda c: sign * c.mean(axis=1))
            for row in (plain, demo)}
    ends = _ahead(_summary(demo), _summary(plain), higher)
    faster = area[demo["label"]].ci_low > area[plain["label"]].ci_high
    parts = [
        f"final greedy {demo['label']} {_interval(demo)} vs {plain['label']} "
        f"{_interval(plain)} ({'higher' if ends else 'not higher'})",
        f"mean training score {_interval(area[demo['label']])} vs "
        f"{_interval(area[plain['label']])} ({'faster' if faster else 'not faster'})",
    ]
    return ends and faster, "; ".join(parts) + f" ({_budget(demo)})"


RULE_FUNCTIONS: dict[str, Callable[[_Context], tuple[bool, str]]] = {
    "C1": _c1, "C2": _c2, "C3": _c3, "C4": _c4, "C5": _c5, "C6": _c6, "C7": _c7,
}
CLAIM_FIGURES = {
    "C1": ("fig4",), "C2": ("fig4",), "C3": ("fig1", "fig2"), "C4": ("fig3",),
    "C5": ("fig5",), "C6": ("fig6",), "C7": ("fig7",),
}
"""The figures whose rows each claim reads."""


def evaluate_claims(rows: pd.DataFrame, results: Results,
                    resamples: int = stats.DEFAULT_RESAMPLES, seed: int = 0) -> list[Verdict]:
    """Every claim's verdict under each protocol in which the claim's figures have a
    PolicyBoost row with the fixed defaults ("paper" alone, not measured, when none has);
    ``rows`` is
    :func:`pb_bench.reporting.aggregate.row_table` of ``results``."""
    verdicts = []
    for claim, rule in RULE_FUNCTIONS.items():
        learners = rows[rows["figure"].isin(CLAIM_FIGURES[claim]) & (rows["kind"] == "learner")
                        & (rows["learner"] == "policyboost")
                        & rows["config"].map(lambda c: _name(c) in ("default", None))]
        protocols = [p for p in PROTOCOLS if (learners["protocol"] == p).any()] or [PROTOCOLS[0]]
        for protocol in protocols:
            ctx = _Context(rows, results, protocol, resamples, seed)
            try:
                ok, evidence = rule(ctx)
            except _Missing as missing:
                verdicts.append(Verdict(
                    claim, protocol, f"not measured (cells missing: {missing})", ""))
                continue
            verdicts.append(Verdict(claim, protocol, HOLDS if ok else FAILS, evidence))
    return verdicts
