"""A concept's roles (which body is the object, which joint is the stroke, ...), read
from the concept's [roles] table when it has one, else from today's [metrics] table.

Generic code asks here instead of naming a concept's bodies or joints."""
from __future__ import annotations

from typing import Any, Optional

__all__ = ["role"]

# [roles] key -> the [metrics] field that carried it before [roles] existed
_METRICS_FIELD = {"stroke_joint": "cylinder_joint"}


def role(rc, key: str) -> Optional[Any]:
    """The value of role `key` in a resolved concept, or None when it declares none."""
    roles = getattr(rc, "roles", None)
    if roles is not None:
        value = roles.get(key) if isinstance(roles, dict) else getattr(roles, key, None)
        if value:
            return value
    metrics = getattr(rc, "metrics", None)
    return getattr(metrics, _METRICS_FIELD.get(key, key), None) if metrics is not None else None
