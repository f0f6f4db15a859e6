"""Learners and reference policies for the paper's domains.

``agents.make(name, **params)`` builds a learner by name; ``agents.load(path)`` reads a
saved learner of any kind. ``agents`` depends on Gymnasium, numpy, numba, LightGBM and
``pb_core`` only, never on ``pb_envs`` or the bench.
"""

from __future__ import annotations

import os
from typing import Any

from agents.base import IterationRecord, Learner
from agents.configs import named_params
from agents.learner_file import read_learner_document
from agents.lspi import LSPI
from agents.nppg import NPPG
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
    name = read_learner_document(path)["learner"]
    if name not in LEARNERS:
        raise ValueError(
            f"invalid learner file {str(path)!r}: unknown learner {name!r}, "
            f"expected one of {', '.join(sorted(LEARNERS))}"
        )
    return LEARNERS[name].load(path)


__all__ = [
    "LEARNERS",
    "LSPI",
    "NPPG",
    "IterationRecord",
    "Learner",
    "PolicyBoost",
    "Reinforce",
    "SarsaLambda",
    "Trajectory",
    "load",
    "make",
]
