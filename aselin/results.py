"""What every frozen result shares: its JSON, derived from its fields.

A result lists in ``JSON`` the names (fields or properties) its JSON contract holds, in the
contract's order; by default every field. Arrays become lists, nested results and dataclasses
their own JSON, and a number JSON cannot hold (an infinite or undefined speed: none in the
sweep) becomes null.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

import numpy as np

__all__ = ["JsonResult", "json_value"]


def json_value(value: Any) -> Any:
    """``value`` as JSON holds it."""
    if hasattr(value, "to_json") and not isinstance(value, type):
        return value.to_json()
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        value = {f.name: getattr(value, f.name) for f in dataclasses.fields(value)}
    if isinstance(value, np.ndarray):
        finite = value.dtype.kind != "f" or bool(np.all(np.isfinite(value)))
        value = value.tolist()
        if finite:  # the time histories: long, and finite (a response that overflows is refused)
            return value
    if isinstance(value, dict):
        return {key: json_value(v) for key, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_value(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    return None if isinstance(value, float) and not math.isfinite(value) else value


class JsonResult:
    """Mixin: ``to_json()`` from the names in ``JSON`` (default: every dataclass field)."""

    JSON: ClassVar[tuple[str, ...] | None] = None

    def to_json(self) -> dict[str, object]:
        names = self.JSON if self.JSON is not None else tuple(f.name for f in dataclasses.fields(self))
        return {name: json_value(getattr(self, name)) for name in names}
