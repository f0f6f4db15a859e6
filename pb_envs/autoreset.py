"""The autoreset options every native vector env of ``pb_envs`` offers, checked in one place.

``autoreset_mode`` is Gymnasium's NEXT_STEP (the default: a finished row restarts at the
next step, which ignores its action) or DISABLED (a finished row is frozen, costing and
drawing nothing, until ``reset(options={"reset_mask": mask})`` restarts the rows of the
mask); the mask may also be given in NEXT_STEP mode, where it restarts those rows at once.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode

AUTORESET_MODES = (AutoresetMode.NEXT_STEP, AutoresetMode.DISABLED)


def checked_autoreset_mode(mode: Any) -> AutoresetMode:
    """``NEXT_STEP`` or ``DISABLED``, given as the enum or its string value."""
    for known in AUTORESET_MODES:
        if mode is known or (isinstance(mode, str) and mode == known.value):
            return known
    raise ValueError(
        f"invalid autoreset_mode {mode!r}: expected AutoresetMode.NEXT_STEP or "
        "AutoresetMode.DISABLED (or 'NextStep' or 'Disabled')"
    )


def checked_reset_mask(mask: Any, num_envs: int) -> np.ndarray:
    """A bool array of shape ``(num_envs,)`` with at least one True, or the one-line error."""
    if (
        isinstance(mask, np.ndarray)
        and mask.dtype == np.bool_
        and mask.shape == (num_envs,)
        and mask.any()
    ):
        return mask
    # Named by its type or shape and dtype: the repr of a long mask spans many lines.
    if not isinstance(mask, np.ndarray):
        described = f"of type {type(mask).__name__}"
    else:
        described = f"of shape {mask.shape} and dtype {mask.dtype}"
        if mask.dtype == np.bool_ and mask.shape == (num_envs,):
            described += " with no True"
    raise ValueError(
        f"invalid reset_mask {described}: expected a bool numpy array of shape "
        f"({num_envs},) with at least one True"
    )
