"""A saved potential read back, every field checked: what a tree learner's file and a
tree policy's file (:mod:`agents.policy`) hold of Ψ.

A discrete potential is saved as ``n_actions``, ``action_columns`` (None, or one row of
column indices per action, -1 for none: :mod:`agents.trees.potential`) and ``model``,
the merged LightGBM model text of its trees (empty before the first tree); a continuous
one as ``models``, one model text per action dimension. Ψ0 is the learner's (a
learner file) or the file's ``initial_value`` (a policy file). Each field is read
through :class:`agents.learner_file.Fields`, so a problem is one line naming the file
and the field: the numbers of features of the models against the observation (and the
action features and the action), the actions the discrete model was fitted over
against ``n_actions``, and the model texts themselves (:mod:`agents.trees.model_text`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.learner_file import Fields, shown
from agents.trees.model_text import model_feature_infos
from agents.trees.potential import TreePotential, VectorTreePotential


def check_model_width(
    state: Fields, key: str, text: str, n_features: int, what: str
) -> list[str] | None:
    """The ``feature_infos`` of a saved model text (None for the empty text of no tree),
    which must be over ``n_features`` features; ``what`` says which."""
    if not text:
        return None
    infos = state.checked(key, lambda: model_feature_infos(text))
    if len(infos) != n_features:
        raise state.fail(key, f"over {len(infos)} features: expected {n_features}, {what}")
    return infos


def check_action_categories(state: Fields, info: str, n_actions: int) -> None:
    """``state.n_actions`` is the number of actions the model was fitted over.

    Its first tree was fitted to trajectories of Ψ0, a constant potential under which
    every action is equally likely, so the categories of the action feature that LightGBM
    kept from that data (:func:`agents.trees.model_text.model_feature_infos`) go up to the
    last action (``none``: the feature took one value, which says nothing of the count).
    """
    if info == "none":
        return
    try:
        categories = [int(c) for c in info.split(":")]
    except ValueError:
        raise state.fail(
            "model", f"its last feature is {info!r}: expected the categorical action"
        ) from None
    actions = max(categories) + 1
    if actions != n_actions:
        raise state.fail(
            "n_actions", f"{n_actions}: expected {actions}, the actions its {state.name}.model "
            f"was fitted over (its action feature's categories 0..{actions - 1})"
        )


def read_action_columns(state: Fields, n_actions: int, width: int) -> np.ndarray:
    """The saved ``action_columns``: one row of column indices (-1: none) per action,
    within the observation's ``width``."""
    what = f"{n_actions} rows of column indices in [-1, {width})"
    columns = state.array("action_columns", (n_actions, "k"), what, integer=True)
    if (columns < -1).any() or (columns >= width).any():
        raise state.fail("action_columns", f"{shown(state.get('action_columns'))}: expected {what}")
    return columns


def read_discrete_potential(
    state: Fields,
    observation_shape: list[int],
    n_actions: int,
    columns: np.ndarray | None,
    initial_value: float,
    **tree_settings: Any,
) -> TreePotential:
    """Ψ over ``n_actions`` actions from ``state.model``, its model over the action
    features of ``columns`` (already read), the observation and the action."""
    width = int(np.prod(observation_shape))
    text = state.text("model", "the LightGBM model text of the trees")
    block = 0 if columns is None else columns.shape[1]
    infos = check_model_width(
        state, "model", text, block + width + 1,
        ("" if columns is None else f"the {block} action features, ")
        + f"the {width} values of observation_shape {observation_shape} and the action",
    )
    if infos is not None:
        check_action_categories(state, infos[-1], n_actions)
    potential = TreePotential(
        n_actions, initial_value=initial_value, action_columns=columns, **tree_settings
    )
    state.checked("model", lambda: potential.load_model_string(text))
    return potential


def read_vector_potential(
    state: Fields,
    observation_shape: list[int],
    n_outputs: int,
    box: str,
    initial_value: float,
    **tree_settings: Any,
) -> VectorTreePotential:
    """Ψ in R^``n_outputs`` from ``state.models``, one model over the observation per
    action dimension (``n_outputs``: those of the action box read before, the field
    ``box`` of the file)."""
    width = int(np.prod(observation_shape))
    models = state.get("models")
    if (not isinstance(models, list) or len(models) != n_outputs
            or not all(isinstance(text, str) for text in models)):
        given = f"a list of {len(models)}" if isinstance(models, list) else shown(models)
        raise state.fail(
            "models", f"{given}: expected a list of {n_outputs} LightGBM model texts, "
            f"one per action dimension of {box}"
        )
    for text in models:
        check_model_width(
            state, "models", text, width,
            f"the {width} values of observation_shape {observation_shape}",
        )
    potential = VectorTreePotential(n_outputs, initial_value=initial_value, **tree_settings)
    state.checked("models", lambda: potential.load_model_strings(models))
    return potential
