"""The paper's experiments as data: one TOML file per figure, expanded into cells.

A **cell** is one run of the leaderboard: a learner trained with one seed, a reference
controller, or the computed optimum, on one env, under one protocol. Its **config** (a
dict of JSON values, :data:`pb_bench.results.CELL_KEYS`) holds everything that determines
its numbers, so its hash names its result file (:mod:`pb_bench.results`): a changed
config is a new cell, computed afresh.

The files ship as package data (``pb_bench/experiments/*.toml``, :data:`SHIPPED`: the
paper's figures, :data:`pb_bench.results.FIGURES`), or live in a directory of the user's
given as ``experiments_dir`` (``pb-bench leaderboard --experiments DIR``, ``pb-bench
report --experiments DIR``). Its figures are its ``*.toml`` files but ``leaderboard.toml``
(:func:`figure_names`: any name of letters, digits, ``_`` and ``-``, such as
``mine.toml``; at least one); a figure named like one of the paper's (``fig4.toml``) is
that figure, edited, and the report judges the paper's claims on it. ``leaderboard.toml``
is optional there: without it the shipped one gives the evaluation seed, the profiles'
evaluations and the envs' keywords, so a user's rows are evaluated as the paper's.
The directory is put first on ``sys.path`` when its figures are read, so the
``module:name`` rows below import the modules beside the TOML files (the current
directory is importable too).

``leaderboard.toml``, what every figure shares::

    [evaluation]
    seed = 1000000                  # the held-out evaluation episodes' reset seed

    [profiles.smoke.evaluation]     # per profile: evaluate every k iterations, on n episodes
    every = 1
    episodes = 3

    [profiles.paper.evaluation]
    every = 10
    episodes = 20

    [envs."PacMan-PB-v0"]           # an env's constructor keywords, as every figure runs it
    decision = "junction"

``figN.toml``, one figure (the keys after ``title`` and ``profiles`` are optional)::

    title = "..."
    expected_reward = false         # record Fig. 5's normalised expected reward per iteration
    save_policies = { seeds = [0], envs = ["MountainCar-PB-v0"] }
                                    # optional: keep the final policy (learner.save) of the
                                    # learner cells of these seeds and envs ({}: all of them)

    [profiles.smoke]                # both profiles, smoke and paper, are required
    seeds = 1                       # the training seeds 0 .. seeds-1
    iterations = 2
    n_trajectories = 4              # m, the trajectories sampled per iteration
    evaluation = { every = 1 }      # optional: overrides leaderboard.toml's for this figure

    [[learners]]                    # a learner row (repeatable)
    label = "PolicyBoost (default)"
    learner = "policyboost"         # a name of agents.LEARNERS, or module:Class (below)
    config = "default"              # optional: one of its named configurations
    params = { tree_depth = 50 }    # optional: constructor arguments over the configuration
    envs = ["MountainCar-PB-v0"]
    protocol = "paper"              # optional: "paper" (default) or "authors"
    grid = { step_size = [0.1, 1.0] }          # optional: the cartesian product of the lists,
    variants = [{ pool_best = 0, pool_uniform = 0 }]  # or explicit points (not both)
    demonstrations = "shipped"      # optional: PolicyBoost's demonstrations

    [[controllers]]                 # a reference controller row (repeatable)
    label = "Random"
    controller = "random"           # a name of pb_bench.running.controllers, or
                                    # module:callable (below)
    envs = ["MountainCar-PB-v0"]

    [optimum]                       # the computed optimum's row (classic domains)
    label = "Optimum"
    envs = ["MountainCar-PB-v0"]

A learner cell's ``params`` are the learner's complete constructor arguments
(``get_params()`` of the learner built from the configuration, the row's params, the
grid point and the profile's m), so a changed default of ``agents`` changes the cell;
``config`` and ``variant`` (the grid point) say where they came from, ``label`` is the
row's name. The horizon is always the env's registered one (``protocol.md``).

**A learner of one's own**, ``learner = "module:Class"``, is a class with the learner
protocol (``agents.base.Learner`` has it; checked when the row is read, each problem
one line):

- ``Class(**hyperparameters)``: keyword arguments only, among them ``n_trajectories``
  (m, set by the profile; the row's ``params`` and grid set the others);
  ``data_arguments``, a class attribute, optionally names those that are data rather
  than hyperparameters (``demonstrations``, if it takes them);
- ``get_params()``: the hyperparameters as a dict of JSON values (the cell's ``params``);
- ``num_envs``: the rows of the vector env (``autoreset_mode`` DISABLED) that ``learn``
  gets, an int >= 1;
- ``learn(env, iterations, seed, callback)``: trains, calling ``callback(record, self)``
  after every iteration, and returns one record per iteration, records like
  ``agents.base.IterationRecord`` (``agents.base.iteration_record`` builds one from the
  iteration's sampled trajectories): ``as_dict()`` with at least ``iteration`` (1, 2,
  ...), ``env_steps`` (so far) and ``mean_metric``, and the attributes ``iteration`` and
  ``env_steps``; a figure with ``expected_reward`` reads ``self.last_sample`` (the
  iteration's ``pb_core.trajectory.Trajectory`` list) in the callback;
- ``act(observations, deterministic=False, rng=None)``: a batch of actions. The greedy
  evaluation follows ``protocol.md``'s tie rule as far as the bench can: a learner whose
  ``policy`` has ``greedy(observations, tie_uniforms)`` (an ``agents.policy.Policy``) is
  evaluated through it, each tie broken by its episode's own uniform; any other gets
  ``act(..., deterministic=True, rng=...)`` with the evaluation's tie generator
  (:mod:`pb_bench.running.user_code`, as ``pb-bench evaluate``), and its actions are
  checked at every step;
- ``save(path)`` and ``load(path)``, for the user (the bench keeps no policy of such a
  learner: ``save_policies`` applies to the learners of ``agents.LEARNERS``).

Such a row takes no ``config`` (no named configurations). **A controller of one's own**,
``controller = "module:callable"``, is a class or factory ``(env, seed=...)`` (``seed``
passed if it takes one) built on the evaluation env, returning an object with the
controller protocol's ``act(observations, deterministic=False)`` (``rows`` and ``rng``
passed if it takes them), its actions checked as a learner's.

Reference rows (controllers, the optimum) are not trained: one cell each, seed 0,
``iterations`` and ``n_trajectories`` 0, ``evaluation.every`` 0. A controller is run on
the profile's held-out evaluation episodes; the optimum's values are the stored
per-start optimum of :mod:`pb_envs.reference`, whose own starts and seed its
``evaluation`` names (``episodes`` = its number of starts, ``seed`` = its seed).

Every problem with a file (unknown keys, unknown learners, configurations, envs or
controllers, a ``module:name`` that does not import or lacks the protocol, wrong types) is one
:class:`ExperimentError` line naming the file, the key and what was expected.
"""

from __future__ import annotations

import inspect
import itertools
import json
import os
import sys
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import gymnasium as gym

import agents
import pb_envs
from agents.configs import available, named_params
from pb_bench.results import FIGURE_NAME, FIGURES, PROFILES, PROTOCOLS
from pb_bench.running.controllers import controllers_for
from pb_bench.running.demonstrations import DEMONSTRATION_ENVS
from pb_bench.running.user_code import import_attribute, is_spec, learner_class
from pb_core.schema import FieldChecker
from pb_envs.reference import optimal_steps

SHIPPED = resources.files("pb_bench").joinpath("experiments")
"""The shipped experiment files' folder, ``pb_bench/experiments`` (package data, no code)."""

class ExperimentError(ValueError):
    """A bad experiment file: one line naming the file, the key and what was expected."""


@dataclass(frozen=True, eq=False)
class Cell:
    """One cell: its ``config`` (:data:`~pb_bench.results.CELL_KEYS`) and what its figure
    asks to keep besides the numbers (its file's ``expected_reward`` and
    ``save_policies``)."""

    config: dict[str, Any]
    expected_reward: bool = False
    save_policy: bool = False


# ----- reading and checking the files ------------------------------------------------


def _directory(experiments_dir: str | os.PathLike | None) -> Any:
    if experiments_dir is None:
        return SHIPPED
    path = Path(experiments_dir)
    if not path.is_dir():
        raise ExperimentError(
            f"invalid experiments directory {str(path)!r}: not a directory (expected one "
            "holding figure files <figure>.toml)"
        )
    return path


def figure_names(experiments_dir: str | os.PathLike | None = None) -> tuple[str, ...]:
    """The figures of the shipped files (:data:`pb_bench.results.FIGURES`) or of
    ``experiments_dir``: its ``*.toml`` files but ``leaderboard.toml``, the paper's names
    first in their order, then the others sorted."""
    if experiments_dir is None:
        return FIGURES
    folder = _directory(experiments_dir)
    found = {path.stem for path in folder.glob("*.toml") if path.stem != "leaderboard"}
    for name in sorted(found):
        if not FIGURE_NAME.match(name):
            raise ExperimentError(
                f"invalid experiments directory {str(folder)!r}: {name + '.toml'!r} is no "
                "figure's name (expected letters, digits, _ and -, not first)"
            )
    if not found:
        raise ExperimentError(
            f"invalid experiments directory {str(folder)!r}: no figure files (expected at "
            "least one <figure>.toml besides leaderboard.toml)"
        )
    return (*(f for f in FIGURES if f in found), *sorted(found - set(FIGURES)))


def _importable(experiments_dir: str | os.PathLike) -> None:
    """Put the experiments directory on ``sys.path``: its ``module:name`` rows import
    from it (the runner's spawned workers get the same path)."""
    folder = str(Path(experiments_dir).resolve())
    if folder not in sys.path:
        sys.path.insert(0, folder)


def _read(experiments_dir: str | os.PathLike | None, name: str) -> tuple[str, dict[str, Any]]:
    """(the file's name for messages, its tables)."""
    file = _directory(experiments_dir).joinpath(f"{name}.toml")
    where = str(file) if experiments_dir is not None else f"pb_bench/experiments/{name}.toml"
    try:
        text = file.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise ExperimentError(f"invalid experiment file {where}: not readable ({error})") from None
    try:
        return where, tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ExperimentError(f"invalid experiment file {where}: not TOML ({error})") from None


class _Checker(FieldChecker):
    """Type checks of one file's values; every failure names the file and the key."""

    def __init__(self, where: str) -> None:
        super().__init__(lambda key, problem: ExperimentError(
            f"invalid experiment file {where}: {key} {problem}"))

    def keys(self, table: Any, key: str, required: Sequence[str], optional: Sequence[str] = ()):
        self.table(table, key or "the file", expected="a table")
        allowed = (*required, *optional)
        for name in table:
            if name not in allowed:
                raise self.fail(
                    _join(key, name), f"is an unknown key, expected one of {', '.join(allowed)}"
                )
        for name in required:
            self.present(table, name, _join(key, name))
        return table

    def name(self, value: Any, key: str, choices: Sequence[str] | None = None) -> str:
        """A non-empty string (one of ``choices``)."""
        return self.string(value, key, choices, non_empty=True)

    def envs(self, value: Any, key: str, allowed: Sequence[str]) -> list[str]:
        self.expect(isinstance(value, list) and bool(value), key, value,
                    "a non-empty list of env ids")
        for k, env_id in enumerate(value):
            self.name(env_id, f"{key}[{k}]", allowed)
        self.expect(len(set(value)) == len(value), key, value, "each env once")
        return list(value)


def _join(key: str, name: str) -> str:
    return f"{key}.{name}" if key else name


@cache
def _env_kwargs_checked(env_id: str, kwargs_json: str) -> str | None:
    """The env's error message with these keywords, or None if it builds."""
    try:
        env = gym.make_vec(
            env_id, num_envs=1, vectorization_mode="vector_entry_point", **json.loads(kwargs_json)
        )
    except (TypeError, ValueError) as error:
        return str(error)
    env.close()
    return None


def leaderboard_settings(experiments_dir: str | os.PathLike | None = None) -> dict[str, Any]:
    """``leaderboard.toml``, checked: ``{"evaluation_seed": int, "evaluation": {profile:
    {"every", "episodes"}}, "envs": {env_id: {keyword: value}}}``; the shipped one when
    ``experiments_dir`` has none."""
    if experiments_dir is not None and not _directory(experiments_dir).joinpath(
            "leaderboard.toml").is_file():
        experiments_dir = None
    where, document = _read(experiments_dir, "leaderboard")
    check = _Checker(where)
    check.keys(document, "", ("evaluation", "profiles"), ("envs",))
    check.keys(document["evaluation"], "evaluation", ("seed",))
    seed = check.integer(document["evaluation"]["seed"], "evaluation.seed", minimum=0)
    check.keys(document["profiles"], "profiles", PROFILES)
    evaluation = {}
    for profile in PROFILES:
        key = f"profiles.{profile}"
        check.keys(document["profiles"][profile], key, ("evaluation",))
        table = check.keys(
            document["profiles"][profile]["evaluation"], f"{key}.evaluation", ("every", "episodes")
        )
        evaluation[profile] = {
            name: check.integer(table[name], f"{key}.evaluation.{name}", 1) for name in table
        }
    envs = check.keys(document.get("envs", {}), "envs", (), pb_envs.ENV_IDS)
    for env_id, kwargs in envs.items():
        key = f'envs."{env_id}"'
        check.keys(kwargs, key, (), tuple(kwargs) if isinstance(kwargs, dict) else ())
        for reserved in ("fixed_start", "num_envs", "autoreset_mode", "render_mode"):
            if reserved in kwargs:
                raise check.fail(
                    f"{key}.{reserved}", "is set by the leaderboard itself, expected another key"
                )
        problem = _env_kwargs_checked(env_id, json.dumps(kwargs, sort_keys=True))
        if problem is not None:
            raise check.fail(key, f"is {kwargs!r}, which {env_id} rejects: {problem}")
    return {"evaluation_seed": seed, "evaluation": evaluation, "envs": envs}


def env_kwargs(env_id: str, experiments_dir: str | os.PathLike | None = None) -> dict[str, Any]:
    """The constructor keywords the leaderboard runs ``env_id`` with (``leaderboard.toml``)."""
    return dict(leaderboard_settings(experiments_dir)["envs"].get(env_id, {}))


def evaluation_settings(
    profile: str = "paper", experiments_dir: str | os.PathLike | None = None
) -> dict[str, int]:
    """``{"every", "episodes", "seed"}`` of a profile's held-out evaluation."""
    settings = leaderboard_settings(experiments_dir)
    return {**settings["evaluation"][profile], "seed": settings["evaluation_seed"]}


def figure_title(figure: str, experiments_dir: str | os.PathLike | None = None) -> str:
    """The ``title`` of the figure's file, checked."""
    where, document = _read(experiments_dir, figure)
    check = _Checker(where)
    check.table(document, "the file", expected="a table")
    check.present(document, "title", "title")
    return check.name(document["title"], "title")


def _accepts_fixed_start(env_id: str) -> bool:
    creator = gym.envs.registration.load_env_creator(gym.spec(env_id).vector_entry_point)
    return "fixed_start" in inspect.signature(creator).parameters


# ----- expanding a figure into cells -------------------------------------------------


def figure_cells(
    figure: str, profile: str, experiments_dir: str | os.PathLike | None = None
) -> list[Cell]:
    """The cells of ``figure`` under ``profile``, in the file's order (rows, then envs,
    grid points and seeds)."""
    names = figure_names(experiments_dir)
    if figure not in names:
        raise ValueError(f"unknown figure {figure!r}: expected one of {', '.join(names)}")
    if profile not in PROFILES:
        raise ValueError(f"unknown profile {profile!r}: expected one of {', '.join(PROFILES)}")
    settings = leaderboard_settings(experiments_dir)
    where, document = _read(experiments_dir, figure)
    if experiments_dir is not None:
        _importable(experiments_dir)
    check = _Checker(where)
    check.keys(
        document, "", ("title", "profiles"),
        ("expected_reward", "save_policies", "learners", "controllers", "optimum"),
    )
    check.name(document["title"], "title")
    expected_reward = check.boolean(
        document.get("expected_reward", False), "expected_reward", expected="true or false"
    )
    keep = _policies_kept(check, document.get("save_policies"))
    budget = _profile(check, document["profiles"], profile, settings)

    def base(env_id: str, kind: str, label: str) -> dict[str, Any]:
        return {
            "figure": figure, "env_id": env_id,
            "env_kwargs": dict(settings["envs"].get(env_id, {})),
            "kind": kind, "learner": None, "config": None, "params": {}, "controller": None,
            "label": label, "variant": {}, "protocol": "paper", "seed": 0, "iterations": 0,
            "n_trajectories": 0, "evaluation": {**budget["evaluation"], "every": 0},
            "demonstrations": None,
        }

    cells: list[dict[str, Any]] = []
    rows = document.get("learners", [])
    if not isinstance(rows, list):
        raise check.fail("learners", f"is {rows!r}, expected an array of tables [[learners]]")
    for k, row in enumerate(rows):
        cells += _learner_cells(check, f"learners[{k}]", row, budget, base)
    rows = document.get("controllers", [])
    if not isinstance(rows, list):
        raise check.fail("controllers", f"is {rows!r}, expected an array of tables [[controllers]]")
    for k, row in enumerate(rows):
        key = f"controllers[{k}]"
        check.keys(row, key, ("label", "controller", "envs"))
        label = check.name(row["label"], f"{key}.label")
        name = check.name(row["controller"], f"{key}.controller")
        if is_spec(name):
            _check_factory(check, f"{key}.controller", name)
        for env_id in check.envs(row["envs"], f"{key}.envs", pb_envs.ENV_IDS):
            fitting = sorted(controllers_for(env_id))
            if not is_spec(name) and name not in fitting:
                raise check.fail(
                    f"{key}.controller",
                    f"is {name!r}, which does not fit {env_id}: expected one of "
                    f"{', '.join(fitting)} or module:callable",
                )
            cells.append({**base(env_id, "controller", label), "controller": name})
    if "optimum" in document:
        key = "optimum"
        row = check.keys(document[key], key, ("label", "envs"))
        label = check.name(row["label"], f"{key}.label")
        for env_id in check.envs(row["envs"], f"{key}.envs", pb_envs.CLASSIC_ENV_IDS):
            reference = optimal_steps(env_id)
            cells.append({
                **base(env_id, "optimum", label),
                "evaluation": {"every": 0, "episodes": int(reference["num_starts"]),
                               "seed": int(reference["seed"])},
            })
    return [
        Cell(config, config["kind"] == "learner" and expected_reward,
             config["kind"] == "learner" and not is_spec(config["learner"]) and keep(config))
        for config in cells
    ]


def _check_factory(check: _Checker, key: str, spec: str) -> None:
    """A controller named ``module:callable``: importable and callable."""
    try:
        value = import_attribute(spec)
    except ValueError as error:
        raise check.fail(key, f"is {spec!r}, which names no controller: {error}") from None
    if not callable(value):
        raise check.fail(key, f"is {spec!r}, a {type(value).__name__}, expected a class or a "
                         "factory (env, seed) of controllers")


def _policies_kept(check: _Checker, table: Any) -> Any:
    """Whether a learner cell's policy is kept, by its config (``save_policies``)."""
    if table is None:
        return lambda config: False
    check.keys(table, "save_policies", (), ("seeds", "envs"))
    seeds = table.get("seeds")
    if seeds is not None and (not isinstance(seeds, list) or not seeds):
        raise check.fail("save_policies.seeds", f"is {seeds!r}, expected a non-empty list of seeds")
    for k, seed in enumerate(seeds or []):
        check.integer(seed, f"save_policies.seeds[{k}]", minimum=0)
    envs = table.get("envs")
    if envs is not None:
        check.envs(envs, "save_policies.envs", pb_envs.ENV_IDS)
    return lambda config: (seeds is None or config["seed"] in seeds) and (
        envs is None or config["env_id"] in envs
    )


def _profile(
    check: _Checker, profiles: Any, profile: str, settings: dict[str, Any]
) -> dict[str, Any]:
    check.keys(profiles, "profiles", PROFILES)
    key = f"profiles.{profile}"
    table = check.keys(
        profiles[profile], key, ("seeds", "iterations", "n_trajectories"), ("evaluation",)
    )
    for other in PROFILES:  # a mistake in the other profile is still a mistake
        check.keys(
            profiles[other], f"profiles.{other}", ("seeds", "iterations", "n_trajectories"),
            ("evaluation",),
        )
    evaluation = dict(settings["evaluation"][profile])
    overrides = check.keys(table.get("evaluation", {}), f"{key}.evaluation", (),
                           ("every", "episodes"))
    for name, value in overrides.items():
        evaluation[name] = check.integer(value, f"{key}.evaluation.{name}", 1)
    return {
        "seeds": check.integer(table["seeds"], f"{key}.seeds", 1),
        "iterations": check.integer(table["iterations"], f"{key}.iterations", 1),
        "n_trajectories": check.integer(table["n_trajectories"], f"{key}.n_trajectories", 1),
        "evaluation": {**evaluation, "seed": settings["evaluation_seed"]},
    }


def _grid_points(check: _Checker, key: str, row: dict[str, Any]) -> list[dict[str, Any]]:
    """The row's grid points (``[{}]`` without a grid)."""
    if "grid" in row and "variants" in row:
        raise check.fail(f"{key}.variants", "is given with grid, expected one of them")
    if "grid" in row:
        grid = row["grid"]
        if not isinstance(grid, dict) or not grid:
            raise check.fail(f"{key}.grid", f"is {grid!r}, expected a table of lists")
        for name, values in grid.items():
            if not isinstance(values, list) or not values:
                raise check.fail(f"{key}.grid.{name}", f"is {values!r}, expected a non-empty list")
        return [dict(zip(grid, point, strict=True)) for point in itertools.product(*grid.values())]
    if "variants" in row:
        variants = row["variants"]
        if not isinstance(variants, list) or not variants or not all(
            isinstance(v, dict) and v for v in variants
        ):
            raise check.fail(
                f"{key}.variants", f"is {variants!r}, expected a non-empty list of tables"
            )
        if any(list(v) != list(variants[0]) for v in variants):
            raise check.fail(f"{key}.variants", "expected the same keys, in order, in every point")
        return [dict(v) for v in variants]
    return [{}]


def _learner_cells(check: _Checker, key: str, row: Any, budget: dict[str, Any], base) -> list:
    check.keys(
        row, key, ("label", "learner", "envs"),
        ("config", "params", "protocol", "grid", "variants", "demonstrations"),
    )
    label = check.name(row["label"], f"{key}.label")
    if is_spec(name := check.name(row["learner"], f"{key}.learner")):
        try:
            learner_type = learner_class(name)
        except ValueError as error:
            raise check.fail(f"{key}.learner", str(error)) from None
    else:
        learner_type = agents.LEARNERS[check.name(name, f"{key}.learner", sorted(agents.LEARNERS))]
    accepted = set(inspect.signature(learner_type).parameters)
    config = row.get("config")
    if config is not None:
        check.name(config, f"{key}.config", (() if is_spec(name) else available(name)) or (
            "(none: it has no named configurations)",))
    params = row.get("params", {})
    if not isinstance(params, dict):
        raise check.fail(f"{key}.params", f"is {params!r}, expected a table")
    protocol = check.name(row.get("protocol", "paper"), f"{key}.protocol", PROTOCOLS)
    demonstrations = row.get("demonstrations")
    if demonstrations is not None:
        check.name(demonstrations, f"{key}.demonstrations", tuple(DEMONSTRATION_ENVS))
        if "demonstrations" not in accepted:
            raise check.fail(f"{key}.demonstrations", f"is given, but {name} takes none")
    points = _grid_points(check, key, row)
    if "n_trajectories" not in accepted:
        raise check.fail(f"{key}.learner", f"is {name!r}, whose constructor takes no "
                         "n_trajectories, expected one (m, the profile's trajectories per "
                         "iteration)")
    hyperparameters = accepted - set(getattr(learner_type, "data_arguments", ()))
    for param in (*params, *points[0]):
        if param not in hyperparameters or param == "n_trajectories":
            what = "the profile's" if param == "n_trajectories" else "not a parameter of " + name
            settable = ", ".join(sorted(hyperparameters - {"n_trajectories"}))
            raise check.fail(
                f"{key}.{'params' if param in params else 'grid'}.{param}",
                f"is {what} (expected some of {settable})",
            )
    both = sorted(set(params) & set(points[0]))
    if both:
        raise check.fail(f"{key}.params.{both[0]}", "is also a grid key, expected one of them")
    cells = []
    for env_id in check.envs(row["envs"], f"{key}.envs", pb_envs.ENV_IDS):
        if demonstrations is not None and DEMONSTRATION_ENVS[demonstrations] != env_id:
            raise check.fail(
                f"{key}.demonstrations",
                f"is {demonstrations!r}, games of {DEMONSTRATION_ENVS[demonstrations]}, but the "
                f"row runs {env_id} (expected no demonstrations there)",
            )
        if protocol == "authors" and not _accepts_fixed_start(env_id):
            raise check.fail(
                f"{key}.protocol",
                f"is 'authors', but {env_id} has no fixed start (expected 'paper')",
            )
        try:
            named = named_params(name, config, env_id) if config is not None else {}
        except ValueError as error:
            raise check.fail(f"{key}.config", f"{config!r} on {env_id}: {error}") from None
        for point in points:
            arguments = {**named, **params, **point, "n_trajectories": budget["n_trajectories"]}
            try:
                learner = learner_type(**arguments)
            except (TypeError, ValueError) as error:
                raise check.fail(key, f"on {env_id} with {point or params}: {error}") from None
            resolved = _resolved_params(check, key, name, learner)
            for seed in range(budget["seeds"]):
                cells.append({
                    **base(env_id, "learner", label),
                    "learner": name, "config": config, "params": resolved,
                    "variant": {param: resolved[param] for param in point},
                    "protocol": protocol, "seed": seed, "iterations": budget["iterations"],
                    "n_trajectories": budget["n_trajectories"],
                    "evaluation": dict(budget["evaluation"]), "demonstrations": demonstrations,
                })
    return cells


def _resolved_params(check: _Checker, key: str, name: str, learner: Any) -> dict[str, Any]:
    """The learner's ``get_params()`` as JSON values, once its ``num_envs`` is checked."""
    rows = getattr(learner, "num_envs", None)
    if not isinstance(rows, int) or isinstance(rows, bool) or rows < 1:
        raise check.fail(f"{key}.learner", f"is {name!r}, whose num_envs is {rows!r}, expected "
                         "the rows of its training vector env, an int >= 1")
    params = learner.get_params()
    try:
        resolved = json.loads(json.dumps(params))
    except (TypeError, ValueError) as error:
        raise check.fail(f"{key}.learner", f"is {name!r}, whose get_params() is no table of "
                         f"JSON values ({error})") from None
    if not isinstance(resolved, dict):
        raise check.fail(f"{key}.learner", f"is {name!r}, whose get_params() is "
                         f"{type(params).__name__}, expected a dict")
    return resolved


def expand(
    profile: str,
    only: Sequence[str] | None = None,
    experiments_dir: str | os.PathLike | None = None,
) -> list[Cell]:
    """Every cell of the figures ``only`` (all of :func:`figure_names` when None) under
    ``profile``, figure by figure."""
    names = figure_names(experiments_dir)
    figures = list(names if only is None else only)
    for figure in figures:
        if figure not in names:
            raise ValueError(f"unknown figure {figure!r}: expected one of {', '.join(names)}")
    return [cell for figure in dict.fromkeys(figures) for cell in figure_cells(
        figure, profile, experiments_dir)]
