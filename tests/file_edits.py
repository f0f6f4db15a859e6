"""Edited copies of a saved file's JSON document, for the tests of its checked reading
(learner files, policy files)."""

from __future__ import annotations

import json
from typing import Any

REMOVE = object()
"""The value that removes the field."""


def with_edit(document: Any, field: str, value: Any) -> Any:
    """A copy of ``document`` with the dotted ``field`` set to ``value`` (or removed)."""
    copy = json.loads(json.dumps(document))
    *parents, last = field.split(".")
    holder = copy
    for parent in parents:
        holder = holder[parent]
    if value is REMOVE:
        del holder[last]
    else:
        holder[last] = value(holder[last]) if callable(value) else value
    return copy
