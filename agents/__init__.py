"""Learners and reference policies for the paper's domains.

``agents.make(name, **params)`` builds a learner by name; ``agents.load(path)`` reads a
saved learner of any kind; ``agents.load_policy(path)`` reads a saved policy
(:mod:`agents.policy`: a policy file, or a learner file's policy), which acts without
its learner. ``agents`` depends on Gymnasium, numpy, numba, LightGBM and
``pb_core`` only, never on ``pb_envs`` or the bench.
"""

from __future__ import annotations

import os
from typing import Any

from agents.base import IterationRecord, Learner
from agents.configs import named_params
from agents.learner_file import FORMAT_VERSION as LEARNER_FORMAT_VERSION
from agents.learner_file import (
    check_learner_document,
    file_error,
    read_json_object,
    read_learner_document,
)
from agents.lspi import LSPI
from agents.nppg import NPPG
from agents.policy import FORMAT_KEY, POLICY_FILE, Policy
from agents.policy import FORMAT_VERSION as POLICY_FORMAT_VERSION
from agents.policyboost import PolicyBoost
from agents.reinforce import Reinforce
from agents.sarsa import SarsaLambda
from pb_core.trajectory import Trajectory

LEARNERS: dict[str, type[Learner]] = {
    PolicyBoost.name: PolicyBoost,
    SarsaLambda.name: SarsaLambda,
    LSPI.name: LSPI,
    Reinforce.name: Reinforce,
    NPPG.name: NPPG,
}
"""Every learner by name."""


def make(
    name: str, config: str | None = None, env_id: str | None = None, **params: Any
) -> Learner:
    """A learner by name, with its hyperparameters as keyword arguments.

    ``config`` names one of its configurations (:mod:`agents.configs`; ``env_id`` picks
    the env's table of a per-env one); ``params`` override the configuration's values.
    """
    if name not in LEARNERS:
        raise ValueError(f"unknown learner {name!r}: expected one of {', '.join(sorted(LEARNERS))}")
    if config is not None:
        params = {**named_params(name, config, env_id), **params}
    return LEARNERS[name](**params)


def load(path: str | os.PathLike) -> Learner:
    """A learner saved with ``save(path)``, whatever its kind."""
    return _learner_of(path, read_learner_document(path))


def _learner_of(path: str | os.PathLike, document: dict[str, Any]) -> Learner:
    """The learner of a learner file's checked document, by its ``learner`` name."""
    name = document["learner"]
    if name not in LEARNERS:
        raise ValueError(
            f"invalid learner file {str(path)!r}: unknown learner {name!r}, "
            f"expected one of {', '.join(sorted(LEARNERS))}"
        )
    return LEARNERS[name].from_document(path, document)


def load_policy(path: str | os.PathLike) -> Policy:
    """The policy in ``path``: a policy file (:meth:`Policy.save`, :mod:`agents.policy`)
    or a learner file (``learner.save``, format 2, such as the leaderboard's kept
    ``.policy.json`` files of before policy files), that learner's policy. Every field is
    checked first; a problem is one line naming the file and the field."""
    document = read_json_object(path, POLICY_FILE)
    if FORMAT_KEY in document:
        return Policy.from_document(path, document)
    if "format_version" in document or "learner" in document:
        return _learner_of(path, check_learner_document(path, document)).policy
    raise file_error(
        path, f"expected a policy file ({FORMAT_KEY} {POLICY_FORMAT_VERSION}) or a learner "
        f"file (format_version {LEARNER_FORMAT_VERSION})", POLICY_FILE,
    )


__all__ = [
    "LEARNERS",
    "LSPI",
    "NPPG",
    "IterationRecord",
    "Learner",
    "Policy",
    "PolicyBoost",
    "Reinforce",
    "SarsaLambda",
    "Trajectory",
    "load",
    "load_policy",
    "make",
]
