"""Validation shared by the parameter dataclasses of the simulation core.

Each dataclass field may carry bounds in its metadata (``min``, ``max``: inclusive;
``gt``: exclusive lower bound). :func:`check_bounds` raises a ``ValueError`` that
names the field, so that a config loader can prefix the group and report
``camera.error_rate=1.5 must be <= 1``. Every float, bounded or not, must also be
finite: NaN passes every comparison and infinity overflows the integer counts
derived from a float (``time_limit_s=inf``), so both fail here, before any other
check of a ``__post_init__`` computes with them.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any


def check_bounds(obj: Any) -> None:
    """Raise ``ValueError`` naming the first field of ``obj`` that is not finite or is outside its bounds.

    Args:
        obj: a dataclass instance; list and tuple fields are checked item by item.

    Raises:
        ValueError: one line, as ``error_rate=nan must be a finite number`` or ``error_rate=1.5 must be <= 1``.
    """
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        values = value if isinstance(value, (list, tuple)) else [value]
        for v in values:
            # bool is an int, and ints are always finite; only floats can be NaN or infinite.
            if isinstance(v, float) and not math.isfinite(v):
                what = "hold only finite numbers" if value is not v else "be a finite number"
                raise ValueError(f"{f.name}={value} must {what}")
            if not isinstance(v, (int, float)):
                continue
            if "min" in f.metadata and v < f.metadata["min"]:
                raise ValueError(f"{f.name}={value} must be >= {f.metadata['min']}")
            if "max" in f.metadata and v > f.metadata["max"]:
                raise ValueError(f"{f.name}={value} must be <= {f.metadata['max']}")
            if "gt" in f.metadata and not v > f.metadata["gt"]:
                raise ValueError(f"{f.name}={value} must be > {f.metadata['gt']}")
