"""Validation shared by the parameter dataclasses of the simulation core.

Each dataclass field may carry bounds in its metadata (``min``, ``max``: inclusive;
``gt``: exclusive lower bound). :func:`check_bounds` raises a ``ValueError`` that
names the field, so that a config loader can prefix the group and report
``camera.error_rate=1.5 must be <= 1``.
"""

from __future__ import annotations

import dataclasses
from typing import Any


def check_bounds(obj: Any) -> None:
    """Raise ``ValueError`` naming the first field of ``obj`` outside its bounds."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        values = value if isinstance(value, (list, tuple)) else [value]
        for v in values:
            if not isinstance(v, (int, float)):
                continue
            if "min" in f.metadata and v < f.metadata["min"]:
                raise ValueError(f"{f.name}={value} must be >= {f.metadata['min']}")
            if "max" in f.metadata and v > f.metadata["max"]:
                raise ValueError(f"{f.name}={value} must be <= {f.metadata['max']}")
            if "gt" in f.metadata and not v > f.metadata["gt"]:
                raise ValueError(f"{f.name}={value} must be > {f.metadata['gt']}")
