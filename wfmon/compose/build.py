"""Every object a config describes, built in one pass down the layers.

The packages below the app layer never see a config: each takes its own parameter dataclasses
(``FireParams``, ``PFParams``, ``ControllerParams``, ...). This module is where a
:class:`~wfmon.compose.config.Config` is read and each piece gets its part: the world (:func:`make_env`), what a
controller may know of it (:func:`make_world`), the belief filters (:func:`make_filters_for`), the controller
(:func:`make_controller_for`) and the training episodes (:func:`make_training_episodes`). The commands
(simulate, evaluate, train, verify) and the Gymnasium facades build through it, and nothing here calls back up
(``wfmon bench`` builds its fixed cases from the parameter dataclasses directly).
"""

from __future__ import annotations

import subprocess
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np

import wfmon
from wfmon.belief import BeliefFilter, FilterChoice, FilterSet, filters_around
from wfmon.compose import plugins
from wfmon.compose.config import Config
from wfmon.compose.plugins import Plugin
from wfmon.control import Controller
from wfmon.sim.fire import FireModel, FireParams
from wfmon.sim.world import WildfireEnv
from wfmon.task.decision import World
from wfmon.task.episode import Episode
from wfmon.task.reward import RewardFunction


def make_env(cfg: Config) -> WildfireEnv:
    """The world a config describes."""
    return WildfireEnv(cfg.fire, cfg.aircraft, cfg.camera, time_limit_s=cfg.time_limit_s,
                       fire_model=fire_model_for(cfg))


class PluginFire:
    """A ``fire_model`` plug-in's factory, as the world calls it: ``(params, rng)`` -> a fresh fire (a class,
    not a closure, so that a training episode holding one pickles into its checkpoint)."""

    def __init__(self, spec: Plugin):
        self.spec = spec

    def __call__(self, params: FireParams, rng: np.random.Generator) -> FireModel:
        fire = plugins.build(self.spec, FireModel, params=params, rng=rng)
        grid = (1, *params.shape)
        for name, shape in (("burning", grid), ("fuel", grid), ("wind", (1, 2))):
            if np.shape(getattr(fire, name)) != shape:
                raise plugins.PluginError(f"fire_model._target_={self.spec.target} built a fire whose {name} is "
                                          f"{np.shape(getattr(fire, name))}, not {shape}")
        return fire


def reward_fn_for(cfg: Config) -> RewardFunction | None:
    """A ``reward_model`` plug-in's reward, built for one episode's use (offered ``reward``, ``penalty`` and
    ``world``), or None for the paper's. Each episode builds its own (a training's episodes too)."""
    if cfg.reward_model is None:
        return None
    return plugins.build(cfg.reward_model, RewardFunction, reward=cfg.reward, penalty=cfg.penalty,
                         world=make_world(cfg))


def fire_model_for(cfg: Config) -> Callable[[FireParams, np.random.Generator], FireModel] | None:
    """The fire of a ``fire_model`` plug-in, built afresh at each episode's start (None: wfmon's own)."""
    return None if cfg.fire_model is None else PluginFire(cfg.fire_model)


def make_world(cfg: Config) -> World:
    """The constants a controller may know (the grid, the aircraft, the cameras)."""
    return World(cfg.fire, cfg.aircraft, cfg.camera)


def make_filters_for(cfg: Config, choice: FilterChoice | Plugin | None = None) -> FilterSet:
    """The belief, passive and reward filters a config asks for (``choice``: instead of ``cfg.filter``).

    The belief filter is built from its target, a built-in's as a plug-in's; the reward's EKF runs beside it
    (the belief EKF itself when it has the reward's parameters), and the particle filter too when it asks for
    ``passive_pf``."""
    choice = choice or cfg.filter
    belief = None if choice.target is None else plugins.build(
        choice, BeliefFilter, fire=cfg.fire, error_rate=cfg.camera.error_rate, aircraft=cfg.aircraft,
        camera=cfg.camera, ekf=cfg.ekf, pf=cfg.pf)
    return filters_around(belief, choice.passive_pf, cfg.pf, cfg.fire, cfg.reward_ekf,
                          error_rate=cfg.camera.error_rate)


def make_episode(cfg: Config, choice: FilterChoice | Plugin | None = None) -> Episode:
    """An episode of a config, the one place its pieces are put together: its world, its filters (``choice``:
    other than the config's own, as a training flies them), the reward's constants and the penalty, and the
    reward of one's own a config names."""
    return Episode(make_env(cfg), make_filters_for(cfg, choice), cfg.reward, cfg.penalty, reward_fn_for(cfg))


def filter_choice(cfg: Config, passive_pf: bool) -> FilterChoice | Plugin:
    """The config's belief filter, with or without the particle filter beside it."""
    return replace(cfg.filter, passive_pf=passive_pf)


def refuse_paper_reward_planner(cfg: Config) -> None:
    """The receding horizon's reward objective is the paper's reward, compiled: not with a reward of one's own.

    Raises:
        PluginError: ``controller=receding_horizon_reward`` with a ``reward_model``.
    """
    if cfg.reward_model is not None and cfg.controller.plans_on_the_paper_reward:
        raise plugins.PluginError(f"controller=receding_horizon_reward plans on the paper's reward; with "
                                  f"reward_model={cfg.reward_model.name} use controller=receding_horizon")


def make_controller_for(cfg: Config) -> Controller:
    """The controller a config names, built from its target (a ``dqn`` loads its policy file), offered
    ``world``, ``penalty`` and ``reward``."""
    refuse_paper_reward_planner(cfg)
    return plugins.build(cfg.controller, Controller, world=make_world(cfg), penalty=cfg.penalty, reward=cfg.reward)


def training_filters(cfg: Config) -> FilterChoice | Plugin:
    """The filters a training run flies: the config's belief filter, no passive particle filter (it only
    measures the wind)."""
    return filter_choice(cfg, passive_pf=False)


def make_training_episodes(cfg: Config) -> Callable[..., Episode]:
    """A factory of fresh training episodes (each with its own world and belief filter, the reward and penalty),
    at the camera's error rate or, called with one, at that rate (``train.error_rate_range``'s draws)."""
    choice = training_filters(cfg)

    def build(error_rate: float | None = None) -> Episode:
        c = cfg if error_rate is None else with_error_rate(cfg, error_rate)
        return make_episode(c, choice)

    return build


def with_error_rate(cfg: Config, error_rate: float) -> Config:
    """``cfg`` with cameras that err at ``error_rate`` (the particle filter's model follows it)."""
    return replace(cfg, camera=replace(cfg.camera, error_rate=error_rate))


def uses_torch(cfg: Config) -> bool:
    """Whether a job's controller may run torch (the DQN, or a plug-in such as an SB3 model): one torch thread
    per worker process then."""
    return isinstance(cfg.controller, Plugin) or cfg.controller.flies_network


def check_plugins(cfg: Config) -> None:
    """Build each plug-in a config names once, so that one that fails does so before any episode flies.

    Raises:
        PluginError: one line naming the key and the target.
    """
    if isinstance(cfg.controller, Plugin):
        make_controller_for(cfg)
    if isinstance(cfg.filter, Plugin):
        make_filters_for(cfg)
    if cfg.fire_model is not None:
        fire_model_for(cfg)(cfg.fire, np.random.default_rng(0))
    if cfg.reward_model is not None:
        reward_fn_for(cfg)
        refuse_paper_reward_planner(cfg)


def code_version() -> str:
    """The package version and, in a git checkout, the commit."""
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, timeout=5,
                                cwd=Path(wfmon.__file__).parent).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        commit = ""
    return f"{wfmon.__version__}+{commit}" if commit else wfmon.__version__
