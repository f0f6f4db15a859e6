"""A learned policy on its own: it acts, saves and loads without its learner.

A learner's policy (``learner.policy``) is its family (:mod:`agents.policies`) over its
preferences, the function of the observation it learned: PolicyBoost's and NPPG's tree
potential Ψ (:mod:`agents.trees.potential`), REINFORCE's table over a grid or linear
Gaussian mean (:mod:`agents.representations`), Sarsa(λ)'s and LSPI's Q(s, ·) over a
Fourier basis (:mod:`agents.linear_q`), with, for Sarsa(λ) over a Box of actions, the
action vectors its choices stand for (``action_set``). ``agents.load_policy(path)``
reads a policy file (:meth:`Policy.save`) or a learner file (``learner.save``, format 2:
that learner's policy), so the bench evaluates, draws and keeps policies with no learner.

Acting, the interface every learner delegates to its policy:

- ``act(observations, deterministic=False, rng=None)``: the actions of a batch, drawn
  from β with ``rng``, or, ``deterministic``, the family's mode with a tie between
  actions of maximal preference broken by one uniform per row from ``rng``
  (``protocol.md``). Without ``rng``: the policy's own generator, which is the learner's
  evaluation stream for ``learner.policy`` (:mod:`agents.base`) and a generator seeded
  with 0 for a loaded policy;
- ``greedy(observations, tie_uniforms)``: (the mode, which rows were ties), row i's tie
  broken by ``tie_uniforms[i]`` (:mod:`agents.policies`);
- ``behaviour_probabilities(observations)``: β(·|s), ``(n, n_actions)``, discrete
  families only.

Every batch is checked first (:func:`check_observations`): finite real numbers of the
shape of the observations the policy was trained on, else one line.

``learner.policy`` is a view of the learner's model, not a copy: it acts as the learner
does now, and a learner that goes on learning changes it. A loaded policy evaluates its
preferences and is not trained further (a loaded tree potential keeps no fitting
settings): to go on learning, load the learner file.

The policy file, format 1: a JSON object, written atomically (:mod:`pb_core.files`)::

    {"policy_format_version": 1,
     "learner": "policyboost",           # the learner that trained it
     "observation_shape": [1],           # of one observation
     "family": {...},                    # one of the families below
     "preferences": {"kind": ..., ...},  # one of the preferences below
     "action_set": null}                 # or one action vector per choice (Sarsa(λ))

``family``::

    {"name": "gibbs", "epsilon": 0.0, "sampling": "greedy"}        # GibbsFamily
    {"name": "epsilon_greedy", "epsilon": 0.01}                    # EpsilonGreedyFamily
    {"name": "gaussian", "width": 0.05, "epsilon": 0.0,            # GaussianFamily over
     "action_low": [-1.0, ...], "action_high": [1.0, ...]}         #   the action box

``preferences`` (the first, third and fifth under a discrete family, the second and
fourth under the Gaussian)::

    {"kind": "tree_potential", "initial_value": 1.0,               # Ψ0, then the trees:
     "n_actions": 2, "action_columns": null, "model": "tree\\n..."}  # agents.trees.saved
    {"kind": "vector_tree_potential", "initial_value": 0.0,
     "models": ["tree\\n...", ...]}                                 # one per dimension
    {"kind": "grid_table", "bins": 10, "low": [...], "high": [...],
     "preferences": [[...], ...]}                                  # a row per cell
    {"kind": "linear_mean", "weights": [[...], ...]}               # a row per dimension
    {"kind": "linear_q", "q": {"low": [...], "high": [...], "order": 3,
                               "weights": [[...], ...]}}            # a row per action

Every field is checked on load, with the readers of the learner file
(:mod:`agents.learner_file`): types, shapes, ranges, finite numbers, the model texts,
and their consistency (the preferences with the observation shape, the family's action
box and the action set's rows). A problem is one ``ValueError`` line, ``invalid policy
file 'PATH': FIELD ...``, naming the dotted field and what was expected.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from agents.learner_file import (
    Fields,
    check_observation_shape,
    file_error,
    read_box,
    read_json_object,
    shown,
)
from agents.linear_q import LinearQ
from agents.policies import (
    SAMPLINGS,
    DiscreteFamily,
    EpsilonGreedyFamily,
    GaussianFamily,
    GibbsFamily,
    PolicyFamily,
)
from agents.representations import (
    GridTable,
    LinearMean,
    read_grid_table,
    read_linear_mean,
)
from agents.trees.potential import TreePotential, VectorTreePotential
from agents.trees.saved import read_action_columns, read_discrete_potential, read_vector_potential
from pb_core.checks import check_choice, check_number, is_int
from pb_core.files import write_json_atomically

POLICY_FILE = "policy file"
"""What the errors call a policy file."""
FORMAT_KEY = "policy_format_version"
"""The key that makes a JSON object a policy file (a learner file has ``format_version``)."""
FORMAT_VERSION = 1
KEYS = ("learner", "observation_shape", "family", "preferences", "action_set")
"""The keys of a policy file besides :data:`FORMAT_KEY`."""

Preferences = TreePotential | VectorTreePotential | GridTable | LinearMean | LinearQ
"""What a family reads: ``values(states)``, ``(n, n_actions)`` or ``(n, k)``."""
DISCRETE_KINDS = {"tree_potential": TreePotential, "grid_table": GridTable,
                  "linear_q": LinearQ}
CONTINUOUS_KINDS = {"vector_tree_potential": VectorTreePotential, "linear_mean": LinearMean}


def check_observations(observations: Any, shape: tuple[int, ...]) -> np.ndarray:
    """A batch of finite observations of ``shape`` as float64, or the one-line error (a
    NaN or an infinity would fall through the trees' splits and the grids' cells to some
    action, as if it were a state)."""
    expected = ", ".join(["n", *map(str, shape)])
    try:
        array = np.asarray(observations)
    except (TypeError, ValueError):
        array = None
    if array is None or array.dtype.kind not in "biuf":
        raise ValueError(
            f"invalid observations {shown(observations)}: expected an array of real "
            f"numbers of shape ({expected})"
        )
    if array.shape[1:] != shape or array.ndim != len(shape) + 1:
        raise ValueError(
            f"invalid observations of shape {array.shape}: expected ({expected}), a batch "
            "of the observations the learner was trained on"
        )
    if not len(array):
        raise ValueError(
            f"invalid observations of shape {array.shape}: expected at least one"
        )
    array = array.astype(np.float64, copy=False)
    if not np.isfinite(array).all():
        not_finite = ~np.isfinite(array)
        row, value = int(np.argwhere(not_finite)[0][0]), array[not_finite][0]
        raise ValueError(f"invalid observation {value} in row {row}: expected finite numbers")
    return array


class Policy:
    """A family over preferences, acting on batches of observations (module docstring).

    ``learner``: the name of the learner that trained it; ``observation_shape``: of one
    observation; ``action_set``: None, or the ``(n_choices, k)`` action vectors that the
    discrete family's choices stand for; ``rng``: the generator of ``act`` without one
    (None: seeded with 0 at the first such call).
    """

    def __init__(
        self,
        learner: str,
        observation_shape: tuple[int, ...],
        family: PolicyFamily,
        preferences: Preferences,
        action_set: np.ndarray | None = None,
        rng: np.random.Generator | None = None,
    ):
        self.learner = learner
        self.observation_shape = tuple(observation_shape)
        self.family = family
        self.preferences = preferences
        self.action_set = action_set
        self._rng = rng

    @property
    def rng(self) -> np.random.Generator:
        """The generator ``act`` draws from when given none."""
        if self._rng is None:
            self._rng = np.random.default_rng(0)
        return self._rng

    def act(
        self,
        observations: np.ndarray,
        deterministic: bool = False,
        rng: np.random.Generator | None = None,
    ) -> np.ndarray:
        """Actions for a batch: drawn from β with ``rng``, or, ``deterministic``, the
        family's mode with its ties broken by one uniform per row from ``rng``
        (``protocol.md``; :meth:`greedy`); without ``rng``, from :attr:`rng`."""
        observations = check_observations(observations, self.observation_shape)
        rng = self.rng if rng is None else rng
        values = self.preferences.values(observations)
        if deterministic:
            return self._played(self.family.greedy(values, rng.random(len(observations)))[0])
        return self._played(self.family.sample(values, rng)[0])

    def greedy(
        self, observations: np.ndarray, tie_uniforms: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(the deterministic actions of a batch, which rows were ties): the family's mode,
        row i's tie broken by its uniform ``tie_uniforms[i]`` in [0, 1)
        (:mod:`agents.policies`). The bench's evaluation draws each episode's uniforms
        from that episode's own generator (``protocol.md``)."""
        observations = check_observations(observations, self.observation_shape)
        choices, tied = self.family.greedy(self.preferences.values(observations), tie_uniforms)
        return self._played(choices), tied

    def behaviour_probabilities(self, observations: np.ndarray) -> np.ndarray:
        """β(·|s), the policy as sampled (exploration included), ``(n, n_actions)``."""
        observations = check_observations(observations, self.observation_shape)
        if not isinstance(self.family, DiscreteFamily):
            raise TypeError("behaviour_probabilities is defined for discrete actions only")
        return self.family.distribution(self.preferences.values(observations))

    def _played(self, choices: np.ndarray) -> np.ndarray:
        """The actions of the choices: with ``action_set``, the listed action vectors."""
        return choices if self.action_set is None else self.action_set[choices]

    # ----- the policy file ---------------------------------------------------------

    def document(self) -> dict[str, Any]:
        """The policy file's JSON object (module docstring)."""
        return {
            FORMAT_KEY: FORMAT_VERSION,
            "learner": self.learner,
            "observation_shape": list(self.observation_shape),
            "family": family_state(self.family),
            "preferences": preferences_state(self.preferences),
            "action_set": None if self.action_set is None else self.action_set.tolist(),
        }

    def save(self, path: str | os.PathLike) -> None:
        """Write the policy file (module docstring), atomically."""
        write_json_atomically(path, self.document())

    @classmethod
    def load(cls, path: str | os.PathLike) -> Policy:
        """The policy saved in the policy file ``path``, every field checked first (module
        docstring); ``agents.load_policy`` reads a learner file too."""
        document = read_json_object(path, POLICY_FILE)
        if FORMAT_KEY not in document:
            raise file_error(
                path, f"{FORMAT_KEY} is missing: expected {FORMAT_VERSION} (a learner file is "
                "read with agents.load_policy or agents.load)", POLICY_FILE,
            )
        return cls.from_document(path, document)

    @classmethod
    def from_document(cls, path: str | os.PathLike, document: dict[str, Any]) -> Policy:
        """The policy of a policy file's JSON object, read from ``path``."""
        top = Fields(path, "", document, (FORMAT_KEY, *KEYS), POLICY_FILE)
        version = top.get(FORMAT_KEY)
        if version != FORMAT_VERSION or not is_int(version):
            raise top.fail(FORMAT_KEY, f"{shown(version)}: expected {FORMAT_VERSION}")
        learner = top.text("learner", "the name of the learner that trained the policy")
        shape = check_observation_shape(path, top.get("observation_shape"), POLICY_FILE)
        family = read_family(top.object("family"))
        preferences = read_preferences(top.object("preferences"), shape, family)
        return cls(learner, tuple(shape), family, preferences, read_action_set(top, preferences))


def family_state(family: PolicyFamily) -> dict[str, Any]:
    """A family's object in the policy file (module docstring)."""
    if isinstance(family, GibbsFamily):
        return {"name": "gibbs", "epsilon": family.epsilon, "sampling": family.sampling}
    if isinstance(family, EpsilonGreedyFamily):
        return {"name": "epsilon_greedy", "epsilon": family.epsilon}
    if isinstance(family, GaussianFamily):
        return {"name": "gaussian", "width": family.width, "epsilon": family.epsilon,
                "action_low": family.low.tolist(), "action_high": family.high.tolist()}
    raise TypeError(f"a policy file holds no {type(family).__name__}")


FAMILIES = ("gibbs", "epsilon_greedy", "gaussian")


def read_family(fields: Fields) -> PolicyFamily:
    """The family of a policy file's ``family``, every field checked."""
    name = fields.get("name")
    if name not in FAMILIES:
        raise fields.fail(
            "name", f"{shown(name)}: expected one of {', '.join(map(repr, FAMILIES))}"
        )
    epsilon = fields.checked(
        "epsilon", lambda: check_number("epsilon", fields.get("epsilon"), 0.0, 1.0)
    )
    if name == "gibbs":
        fields.only(("name", "epsilon", "sampling"))
        sampling = fields.checked(
            "sampling", lambda: check_choice("sampling", fields.get("sampling"), SAMPLINGS)
        )
        return GibbsFamily(epsilon, sampling)
    if name == "epsilon_greedy":
        fields.only(("name", "epsilon"))
        return EpsilonGreedyFamily(epsilon)
    fields.only(("name", "width", "epsilon", "action_low", "action_high"))
    width = fields.number("width", 0.0, np.inf, "the Gaussian's width σ")
    low, high = read_box(fields)
    return GaussianFamily(width, low, high, epsilon)


def preferences_state(preferences: Preferences) -> dict[str, Any]:
    """The preferences' object in the policy file (module docstring)."""
    if isinstance(preferences, TreePotential | VectorTreePotential):
        kind = "tree_potential" if isinstance(preferences, TreePotential) else (
            "vector_tree_potential")
        return {"kind": kind, "initial_value": preferences.initial_value,
                **preferences.state()}
    if isinstance(preferences, GridTable):
        return {"kind": "grid_table", "bins": preferences.grid.bins, **preferences.state()}
    if isinstance(preferences, LinearMean):
        return {"kind": "linear_mean", **preferences.state()}
    if isinstance(preferences, LinearQ):
        return {"kind": "linear_q", "q": preferences.state()}
    raise TypeError(f"a policy file holds no {type(preferences).__name__}")


def read_preferences(
    fields: Fields, observation_shape: list[int], family: PolicyFamily
) -> Preferences:
    """The preferences of a policy file's ``preferences`` under ``family``, every field
    checked (module docstring)."""
    kind = fields.get("kind")
    kinds = CONTINUOUS_KINDS if isinstance(family, GaussianFamily) else DISCRETE_KINDS
    if kind not in kinds:
        raise fields.fail(
            "kind", f"{shown(kind)}: expected one of {', '.join(map(repr, kinds))}, the "
            f"preferences a {family_state(family)['name']} family reads"
        )
    box = "family.action_low"
    if kind == "tree_potential":
        fields.only(("kind", "initial_value", "n_actions", "action_columns", "model"))
        initial_value = fields.finite("initial_value", "Ψ0, the potential before its trees")
        n_actions = fields.integer("n_actions", 1)
        columns = None if fields.get("action_columns") is None else read_action_columns(
            fields, n_actions, int(np.prod(observation_shape))
        )
        return read_discrete_potential(
            fields, observation_shape, n_actions, columns, initial_value
        )
    if kind == "vector_tree_potential":
        fields.only(("kind", "initial_value", "models"))
        initial_value = fields.finite("initial_value", "Ψ0, the potential before its trees")
        return read_vector_potential(
            fields, observation_shape, len(family.low), box, initial_value
        )
    if kind == "grid_table":
        fields.only(("kind", "bins", "low", "high", "preferences"))
        bins = fields.integer("bins", 1)
        return read_grid_table(fields, observation_shape, bins, f"{fields.name}.bins")
    if kind == "linear_mean":
        fields.only(("kind", "weights"))
        return read_linear_mean(fields, observation_shape, len(family.low), box)
    fields.only(("kind", "q"))
    return LinearQ.from_fields(fields.object("q"), None, tuple(observation_shape))


def read_action_set(top: Fields, preferences: Preferences) -> np.ndarray | None:
    """A policy file's ``action_set``: None, or one finite action vector per action of
    the discrete preferences."""
    if top.get("action_set") is None:
        return None
    n_actions = getattr(preferences, "n_actions", None)
    if n_actions is None:
        raise top.fail(
            "action_set", f"{shown(top.get('action_set'))}: expected None, as the family's "
            "actions are continuous"
        )
    return top.array(
        "action_set", (n_actions, "k"),
        f"one action vector per action of the preferences ({n_actions})",
    )
