"""The object a dotted path names (``pkg.module.Class``, ``pkg.module.function``, ``pkg.module.Class.method``):
the one resolver behind every piece's ``_target_`` (built-in or plug-in) and the fire's ``wind_field`` functions;
and the call that offers a target the keyword arguments its signature names."""

from __future__ import annotations

import importlib
import inspect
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


def protocol_members(protocol: type) -> tuple[str, ...]:
    """The attributes and methods a ``typing.Protocol`` class declares (its own and its bases'), in order.

    ``isinstance`` against a runtime-checkable protocol answers yes or no; a plug-in's error names what it
    lacks, so the builder asks for each of these."""
    names: list[str] = []
    for cls in reversed(protocol.__mro__):
        if cls is object or not getattr(cls, "_is_protocol", False) or cls.__name__ in ("Protocol", "Generic"):
            continue
        own = [*getattr(cls, "__annotations__", {}),
               *(k for k, v in vars(cls).items() if callable(v) and (not k.startswith("_") or k == "__call__"))]
        names += [n for n in own if n not in names and not n.startswith("_abc")]
    return tuple(names)


def call_offering(target: Any, kwargs: dict, offered: dict) -> Any:
    """``target(**kwargs, **some_of_offered)``: of ``offered``, the keywords its signature names (all of them if it
    takes ``**kwargs``) and ``kwargs`` does not set. A piece asks for what it uses (``world``, ``penalty``, ...),
    which ``hydra.utils.instantiate`` cannot do: it passes every key, and only as config values."""
    return target(**kwargs, **{k: v for k, v in offered.items() if k not in kwargs and accepts(target, k)})


def accepts(target: Any, name: str) -> bool:
    """Whether calling ``target`` can take keyword ``name``."""
    try:
        params = inspect.signature(target).parameters
    except (TypeError, ValueError):
        return False
    return name in params or any(p.kind == p.VAR_KEYWORD for p in params.values())
