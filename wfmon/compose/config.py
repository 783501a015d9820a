"""Hydra configuration: dataclass schemas for ``conf/`` and a loader with one-line errors.

The schemas are the simulation core's own parameter dataclasses, so a key that
the core does not know cannot be set, and each dataclass checks its values.
Only this module and the CLI know about Hydra.
"""

from __future__ import annotations

import dataclasses
import functools
import re
from dataclasses import dataclass, field
from typing import Any

from hydra import compose, initialize_config_module
from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf
from omegaconf.errors import InterpolationResolutionError

from wfmon.belief import EKFParams, FilterChoice, FilterKind, PFParams
from wfmon.bounds import check_bounds
from wfmon.compose.plugins import is_plugin, plugin_from
from wfmon.compose.resources import check_memory
from wfmon.control import ControllerKind, ControllerParams
from wfmon.control.features import DQNParams
from wfmon.errors import ConfigError, UserError
from wfmon.learn.params import TrainParams
from wfmon.sim.aircraft import AircraftParams
from wfmon.sim.camera import CameraParams
from wfmon.sim.fire import FireParams
from wfmon.task.reward import PenaltyParams, RewardParams

CONFIG_MODULE = "wfmon.conf"


@dataclass
class RenderParams:
    """What ``wfmon simulate`` draws."""

    gif: bool = True
    frame_every_s: float = field(default=2.5, metadata={"gt": 0})
    fps: int = field(default=8, metadata={"min": 1})
    dpi: int = field(default=80, metadata={"min": 10})

    def __post_init__(self) -> None:
        check_bounds(self)


@dataclass
class EvaluateParams:
    """How ``wfmon evaluate`` runs (not part of what it evaluates)."""

    dir: str = "outputs/evaluate"
    n_jobs: int = field(default=2, metadata={"min": 1})
    threads: int = field(default=0, metadata={"min": 0})  # each worker's; 0: share the cores (wfmon.runtime)
    trace_seed: int = 0  # this seed's trajectory and final maps are kept for the trajectory figures (-1: none)
    skip_missing_policy: bool = False  # a dqn job without its policy file is skipped (sweeps) instead of failing
    quiet: bool = False
    flown_file: str = ""  # set by wfmon evaluate: where its jobs add up the episodes they fly themselves

    def __post_init__(self) -> None:
        check_bounds(self)


@dataclass
class Config:
    """The primary config (``conf/config.yaml``)."""

    fire: FireParams = field(default_factory=FireParams)
    aircraft: AircraftParams = field(default_factory=AircraftParams)
    camera: CameraParams = field(default_factory=CameraParams)
    filter: Any = field(default_factory=FilterChoice)  # FilterChoice | Plugin (OmegaConf takes no unions)
    ekf: EKFParams = field(default_factory=EKFParams)
    reward_ekf: EKFParams = field(default_factory=EKFParams.reference)
    pf: PFParams = field(default_factory=PFParams)
    controller: Any = field(default_factory=ControllerParams)  # ControllerParams | Plugin
    penalty: PenaltyParams = field(default_factory=PenaltyParams)
    reward: RewardParams = field(default_factory=RewardParams)
    reward_model: Any = None  # Plugin | None: a reward of the user's own (its _target_); None: the paper's
    fire_model: Any = None  # Plugin | None: a fire of the user's own in the world (its _target_); None: wfmon's
    dqn: DQNParams = field(default_factory=DQNParams)
    train: TrainParams = field(default_factory=TrainParams)
    render: RenderParams = field(default_factory=RenderParams)
    evaluate: EvaluateParams = field(default_factory=EvaluateParams)
    profile_name: str = "default"
    policy_suffix: str = ""  # the profile's own DQN policies: results/policies/dqn_<filter>_<penalty><suffix>.pt
    seed: int = field(default=0, metadata={"min": 0})
    seeds: int = field(default=20, metadata={"min": 1})
    first_seed: int = field(default=0, metadata={"min": 0})
    time_limit_s: float = field(default=300.0, metadata={"gt": 0})
    out_dir: str = "outputs/simulate"

    def __post_init__(self) -> None:
        check_bounds(self)


PLUGGABLE = {"controller": ControllerParams, "filter": FilterChoice}
"""Config groups whose option may name a ``_target_`` instead of a built-in kind, and the schema of the built-in
options (each of their YAML files lists it first in its defaults, as ``base_controller``)."""
OPTIONAL_PLUGINS = ("fire_model", "reward_model")
"""Top-level keys that are null unless a plug-in is chosen (``fire_model=my_fire``)."""
BUILTIN_NAMES = {"controller": (*(k.value for k in ControllerKind), "dqn_finetune", "dqn_wfmon", "dqn_4ac"),
                 "filter": tuple(k.value for k in FilterKind)}
"""Names results give the built-in pieces, which a plug-in's ``name`` may not take."""

def register_schemas() -> None:
    """Make ``base_config`` available to the defaults list of ``conf/config.yaml``, and each pluggable group's
    schema (``base_controller``, ``base_filter``) to its built-in options.

    In ``base_config`` the pluggable groups are left open (any node), so that an option with a ``_target_`` and
    its own keys merges; a built-in option takes its group's schema from its defaults list, so that its keys
    and their types are checked as the schema's (and :func:`to_params` checks any other node against it)."""
    store = ConfigStore.instance()
    node = OmegaConf.structured(Config)
    for key, schema in PLUGGABLE.items():
        node[key] = MISSING
        store.store(group=key, name=f"base_{key}", node=schema)
    for key in OPTIONAL_PLUGINS:
        node[key] = None
    store.store(name="base_config", node=node)


def _one_line(exc: BaseException | None) -> str:
    """The first line of each distinct message in an exception chain, joined."""
    parts: list[str] = []
    while exc is not None:
        lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
        if lines and "$VALUE" not in lines[0]:
            head = lines[0].rstrip(".")
            if "Available options" in str(exc):  # a wrong group option: list the right ones (not the schemas)
                options = lines[1 : next((i for i, ln in enumerate(lines) if ln.startswith("Config search")), None)]
                head += " (" + " ".join(o for o in options if not o.startswith("base_")) + ")"
            if head not in parts:
                parts.append(head)
        exc = exc.__cause__ or exc.__context__
    return ": ".join(parts)


_UNKNOWN_KEY = re.compile(r"Could not override '([^']+)': Key '([^']+)' not in")
_UNKNOWN_OPTION = re.compile(r"Could not find '([^'/]+)/([^']+)' \(Available options in '[^']+': ([^)]*)\)")


def did_you_mean(message: str) -> str:
    """``message`` (a one-line config error) with the nearest known key or group option offered, when it names
    an unknown one that is close to one (``controler`` -> ``controller``, ``heuristc`` -> ``heuristic``)."""
    import difflib

    unknown = _UNKNOWN_KEY.search(message)
    if unknown:
        path, key = unknown.groups()
        parent = path.rpartition(".")[0]
        names = _keys_at(parent)
    else:
        unknown = _UNKNOWN_OPTION.search(message)
        if not unknown:
            return message
        parent, key, options = unknown.groups()
        names = options.split()  # _one_line has left the schemas (base_*) out
    close = difflib.get_close_matches(key, names, n=1, cutoff=0.6)
    if not close:
        return message
    better = f"{parent}.{close[0]}" if unknown.re is _UNKNOWN_KEY and parent else close[0]
    return f"{message}; did you mean {better!r}?"


@functools.cache
def _base_config() -> DictConfig | None:
    try:
        return compose_config([])
    except ConfigError:
        return None


def _keys_at(parent: str) -> list[str]:
    """The keys of the default config at the dotted ``parent`` ("" the top: every group and key)."""
    base = _base_config()
    node = base if not parent or base is None else OmegaConf.select(base, parent, default=None)
    return [str(k) for k in node.keys() if k != "hydra"] if OmegaConf.is_config(node) and hasattr(node, "keys") \
        else []


def compose_config(overrides: list[str] | None = None, config_name: str = "config") -> DictConfig:
    """Compose ``conf/<config_name>.yaml`` with command-line style overrides.

    Raises:
        ConfigError: an unknown key or group option, or a value of the wrong type.
    """
    register_schemas()
    try:
        with initialize_config_module(CONFIG_MODULE, version_base="1.3"):
            return compose(config_name, overrides=list(overrides or []))
    except Exception as exc:  # Hydra raises several types; all are config errors here.
        raise ConfigError(did_you_mean(_one_line(exc))) from exc


def to_params(cfg: DictConfig, workers: int | None = None) -> Config:
    """Build the typed config, checking every value's bounds, then that it fits in memory.

    Raises:
        ConfigError: naming the first bad key, as ``camera.error_rate=1.5 must be <= 1``,
            or the keys of a config too big for the machine (:func:`wfmon.compose.resources.check_memory`).
    """
    values: dict[str, Any] = {}
    top = {f.name for f in dataclasses.fields(Config)}
    unknown = [k for k in cfg if k not in top and k != "hydra"]
    if unknown:
        raise ConfigError(f"{unknown[0]}: not a key of wfmon's config (wfmon --help lists the groups)")
    for f in dataclasses.fields(Config):
        node = cfg[f.name]
        _check_known_keys(node, f.name)
        try:
            if f.name in PLUGGABLE or f.name in OPTIONAL_PLUGINS:
                values[f.name] = _pluggable(node, f.name)
                continue
            values[f.name] = OmegaConf.to_object(node) if isinstance(node, DictConfig) else node
        except UserError as exc:  # a plug-in's: already one line naming its key
            raise ConfigError(str(exc)) from exc
        except InterpolationResolutionError as exc:  # ${...} that does not resolve: Hydra's words, one line
            raise ConfigError(_one_line(exc)) from exc
        except ValueError as exc:
            raise ConfigError(f"{_key_path(node, f.name, str(exc))}{str(exc).partition('=')[1]}"
                              f"{str(exc).partition('=')[2]}") from exc
        except Exception as exc:
            raise ConfigError(_one_line(exc)) from exc
    try:
        params = Config(**values)
    except ValueError as exc:
        raise ConfigError(str(exc)) from exc

    check_memory(params, workers)  # a config too big for the machine fails here, not in numpy or in swap
    return params


def _check_known_keys(node: Any, prefix: str) -> None:
    """A key added with ``+`` to a typed node (``+fire.bogus=1``) is an error, as a key set without ``+`` is.

    Raises:
        ConfigError: ``+fire.bogus: fire has no key bogus``.
    """
    if not isinstance(node, DictConfig):
        return
    schema = OmegaConf.get_type(node)
    if not dataclasses.is_dataclass(schema):
        return  # a plug-in's node: its keys are its constructor's
    names = {f.name for f in dataclasses.fields(schema)}
    for key in node:
        if key not in names:
            raise ConfigError(f"{prefix}.{key}: {prefix} has no key {key!r} (its keys: {', '.join(sorted(names))})")
        _check_known_keys(node._get_node(key), f"{prefix}.{key}")


def _pluggable(node: Any, key: str) -> Any:
    """A pluggable group's value: a :class:`Plugin` for a node with ``_target_``, else its built-in schema's
    dataclass (a node of the user's own without ``_target_`` is checked against the schema here)."""
    if node is None and key in OPTIONAL_PLUGINS:
        return None
    schema = PLUGGABLE.get(key)
    if isinstance(node, DictConfig) and OmegaConf.get_type(node) is schema:  # a built-in option
        return OmegaConf.to_object(node)
    container = OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else node
    if is_plugin(container):
        plugin = plugin_from(container, key)
        if plugin.name in BUILTIN_NAMES.get(key, ()):
            raise ConfigError(f"{key}.name={plugin.name} is a built-in {key}'s name; give the plug-in another")
        return plugin
    if key in OPTIONAL_PLUGINS:
        raise ConfigError(f"{key}: a {key} option must name a _target_ (docs/extending.md)")
    try:
        return OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(schema), node))
    except Exception as exc:
        raise ConfigError(f"{key}: {_one_line(exc)}") from exc


def _key_path(node: Any, prefix: str, message: str) -> str:
    """The full key of the field a nested schema's error names (``controller.heuristic.gain``, not
    ``controller.gain``): the first key below ``node`` whose last part is the message's field name."""
    name = message.partition("=")[0]
    return _find_key(node, prefix, name) or f"{prefix}.{name}"


def _find_key(node: Any, prefix: str, name: str) -> str | None:
    if not isinstance(node, DictConfig):
        return None
    if name in node:
        return f"{prefix}.{name}"
    children = (_find_key(node._get_node(k), f"{prefix}.{k}", name) for k in node)
    return next((found for found in children if found), None)


def load_config(overrides: list[str] | None = None, config_name: str = "config", workers: int | None = None
                ) -> tuple[DictConfig, Config]:
    """Compose and validate: the raw config (to save beside results) and the typed one. ``workers``: the
    processes that will fly its episodes at once (None: ``evaluate.n_jobs``; 1 for simulate and train)."""
    cfg = compose_config(overrides, config_name)
    return cfg, to_params(cfg, workers)
