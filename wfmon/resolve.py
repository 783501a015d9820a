"""The object a dotted path names (``pkg.module.Class``, ``pkg.module.function``, ``pkg.module.Class.method``):
the one resolver behind plug-ins' ``_target_`` and the fire's ``wind_field`` functions."""

from __future__ import annotations

import importlib
from typing import Any

from wfmon.errors import first_line


def resolve(path: str) -> Any:
    """Import the longest prefix of ``path`` that is a module and follow the rest as attributes.

    Raises:
        LookupError: why it does not resolve (no such module, the module failing on import, no such attribute).
    """
    parts = path.split(".")
    reason = f"no module {parts[0]!r}"
    for i in range(len(parts), 0, -1):  # the longest prefix that imports is the module
        module_name = ".".join(parts[:i])
        try:
            obj = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name is not None and not module_name.startswith(exc.name):  # it imports, but not what it needs
                reason = f"{module_name}: {first_line(exc)}"
                break
            reason = first_line(exc)
            continue
        except Exception as exc:  # the module itself fails on import
            reason = f"importing {module_name} failed: {type(exc).__name__}: {first_line(exc)}"
            break
        try:
            for attr in parts[i:]:
                obj = getattr(obj, attr)
            return obj
        except AttributeError:
            reason = f"module {module_name} has no {'.'.join(parts[i:])}"
            break
    raise LookupError(reason)
