"""One builder for every controller, belief filter, fire model and reward: built-in or plug-in, each is built
from its ``_target_``.

A plug-in's config node names its ``_target_`` (an importable class, or a function that returns the object), in
the manner of ``hydra.utils.instantiate``; the node's other keys are its keyword arguments, except the ones wfmon
reads itself (:data:`RESERVED`). A built-in option's ``_target_`` follows from its ``kind``
(``wfmon.control.TARGETS``, ``wfmon.belief.TARGETS``), and its schema's fields are offered, not passed. To both,
wfmon offers what the piece needs to know of the run (the grid, the aircraft, the penalty, ...) as keyword
arguments, each only when the callable's signature names it (or takes ``**kwargs``), so that a piece asks for
what it uses; what comes back must have every member of the piece's ``typing.Protocol``. docs/extending.md walks
through a plug-in.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Protocol

from wfmon.errors import UserError, first_line
from wfmon.resolve import call_offering, protocol_members, resolve

RESERVED = ("_target_", "name", "passive_pf")
"""Keys of a plug-in's node that wfmon reads and does not pass on: ``name`` (its results column; default: the
target's last part in snake case) and, for a filter, ``passive_pf`` (a particle filter beside it for the wind)."""


class PluginError(UserError):
    """A ``_target_`` that does not import, does not build, or builds something without the protocol's methods."""


@dataclass(frozen=True)
class Plugin:
    """A piece a config builds by ``_target_``.

    Attributes:
        key: the config key it sits under (``controller``), for messages.
        target: the dotted path of the callable.
        kwargs: the node's keys but :data:`RESERVED`, passed to it.
        name: what results call it (their ``controller`` or ``filter`` column).
        passive_pf: a filter plug-in: run the particle filter beside it for its wind estimate.
    """

    key: str
    target: str
    kwargs: dict = field(default_factory=dict, hash=False)
    name: str = ""
    passive_pf: bool = False

    @property
    def kind(self) -> str:
        """The name, where a built-in piece has its kind."""
        return self.name

    flies_network = False  # a plug-in controller builds itself (an SB3 model loads its own file)
    plans_on_the_paper_reward = False

    @property
    def offers(self) -> dict:
        """Nothing offered besides the run's context: the node's keys are its keyword arguments."""
        return {}

    @property
    def origin(self) -> str:
        return f"{self.key}._target_={self.target}"

    @property
    def runs_particles(self) -> bool:
        """A filter plug-in: whether the particle filter runs beside it."""
        return self.passive_pf

    def ekf_count(self, ekf: Any = None, reward_ekf: Any = None) -> int:
        """A filter plug-in: the reward's EKF runs beside it."""
        return 1

    @property
    def results_name(self) -> str:
        return self.name

    @property
    def policy(self) -> str:
        """No DQN policy file (the evaluate command asks every controller)."""
        return ""

    def __str__(self) -> str:
        return self.name


def snake_case(name: str) -> str:
    """``FrontierPlanner`` -> ``frontier_planner``."""
    return re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "_", name).lower()


def is_plugin(node: Any) -> bool:
    """Whether a config node (a dict) names a ``_target_``."""
    return isinstance(node, dict) and "_target_" in node


def plugin_from(node: dict, key: str) -> Plugin:
    """The plug-in a config node describes; its target must import.

    Raises:
        PluginError: ``key._target_`` is not a dotted path to something importable, or ``name`` is not a string.
    """
    target = node["_target_"]
    if not isinstance(target, str) or not target.strip():
        raise PluginError(f"{key}._target_={target!r} must be the dotted path of a class or function")
    resolve_target(target, key)
    name = node.get("name") or snake_case(target.rpartition(".")[2])
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_.\-]+", name):
        raise PluginError(f"{key}.name={name!r} must be letters, digits, '_', '-' or '.' (it names results)")
    passive = node.get("passive_pf", False)
    if not isinstance(passive, bool):
        raise PluginError(f"{key}.passive_pf={passive!r} must be true or false")
    kwargs = {k: v for k, v in node.items() if k not in RESERVED}
    unset = [k for k, v in kwargs.items() if v == "???"]
    if unset:
        raise PluginError(f"{key}.{unset[0]} must be set: {key}.{unset[0]}=...")
    return Plugin(key, target, kwargs, name, passive)


def resolve_target(target: str, key: str) -> Any:
    """The object a dotted path names (``pkg.module.Class`` or ``pkg.module.Class.method``).

    Raises:
        PluginError: naming the key and why it does not import (the module missing, or the attribute).
    """
    try:
        return resolve(target)
    except LookupError as exc:
        raise PluginError(f"{key}._target_={target}: cannot import it ({exc.args[0]}); is its package installed "
                          f"or on PYTHONPATH?") from None


class Buildable(Protocol):
    """What :func:`build` reads of a piece's config: a :class:`Plugin`, or a built-in option's schema
    (``ControllerParams``, ``FilterChoice``)."""

    key: str  # the config key, for messages
    target: str | None  # the dotted path of the callable (a filter's None: no belief map, nothing to build)
    kwargs: dict  # passed as they are (a plug-in's node)
    offers: dict  # offered by signature (a built-in schema's fields)
    origin: str  # what the user chose, for messages: ``controller._target_=pkg.Planner``, ``filter=pf``


def build(spec: Buildable, protocol: type, **context: Any) -> Any:
    """Call the piece's target with its keyword arguments and those of ``context`` and ``spec.offers`` its
    signature accepts, and check that what it returns has every member of ``protocol``.

    Raises:
        PluginError: the call fails on its arguments, or the object lacks one of the protocol's members.
    """
    from hydra.utils import instantiate

    target = resolve_target(spec.target, spec.key)
    try:
        kwargs = instantiate(spec.kwargs, _convert_="all") if spec.kwargs else {}  # a nested _target_ is built too
        obj = call_offering(target, kwargs, {**context, **spec.offers})  # wfmon's objects as they are
    except UserError:  # already one line naming its key (a missing model file)
        raise
    except Exception as exc:
        cause = exc.__cause__ or exc
        raise PluginError(f"{spec.origin}: building it failed: {type(cause).__name__}: {first_line(cause)}") from None
    missing = [m for m in protocol_members(protocol) if not hasattr(obj, m)]
    if missing:
        raise PluginError(f"{spec.origin} built a {type(obj).__name__} without "
                          f"{', '.join(missing)} (docs/extending.md lists what a {spec.key} needs)")
    return obj
