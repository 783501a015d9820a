"""One aircraft as a Gymnasium env; the other aircraft follow a wfmon controller."""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from wfmon.compose.build import make_controller_for
from wfmon.envs.core import RENDER_MODES, SurveillanceCore, check_render_mode, env_config, observation_space

OTHER_CONTROLLERS = ("random", "heuristic", "receding_horizon", "dqn")


class WildfireSurveillanceEnv(gym.Env):
    """Wildfire surveillance from aircraft 0's seat; registered as ``wfmon/WildfireSurveillance-v0``.

    The observation, the action and the reward are aircraft 0's in
    :class:`~wfmon.envs.WildfireParallelEnv` (see its docstring). The other
    aircraft are flown by ``other``, a wfmon controller that sees the same belief
    map: ``"heuristic"`` (default), ``"random"``, ``"receding_horizon"``, or
    ``"dqn"`` (``other_policy``, by default the committed policy of the same
    filter and penalty, ``results/policies/dqn_<filter>_<penalty>.pt``). With
    ``overrides=["aircraft.count=1"]`` aircraft 0 flies alone; with more, each
    other aircraft is ``other``'s.

    ``terminated``: the fire reached the grid's edge or burnt out; ``truncated``:
    the flight time limit passed. The final ``info["metrics"]`` holds the
    harness's metrics that have a value (the unmeasured ones are absent, not NaN).
    ``reset(seed=s)`` flies the episode of seed ``s`` (``wfmon simulate seed=s``'s
    fire and start poses); ``reset()`` draws the next seed from ``np_random``.

    Args:
        filter, penalty, overrides, passive_pf, render_mode: as for the parallel env.
        other: the other aircraft's controller.
        other_policy: its policy file when ``other="dqn"`` (empty: the committed one).
    """

    metadata = {"render_modes": RENDER_MODES, "render_fps": 4}

    def __init__(self, filter: str = "ekf", penalty: str = "off", other: str = "heuristic", other_policy: str = "",
                 overrides: Sequence[str] = (), passive_pf: bool = False, render_mode: str | None = None):
        if other not in OTHER_CONTROLLERS:
            raise ValueError(f"other={other!r}: choose one of {', '.join(OTHER_CONTROLLERS)}")
        self.render_mode = check_render_mode(render_mode)
        extra = [f"controller={other}"] + ([f"controller.policy={other_policy}"] if other_policy else [])
        cfg = env_config(filter, penalty, [*extra, *overrides])
        self.core = SurveillanceCore(cfg, passive_pf)
        self.other = make_controller_for(cfg)
        self.observation_space = observation_space(cfg)
        self.action_space = spaces.Discrete(2)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        episode_seed = seed if seed is not None else int(self.np_random.integers(2**31 - 1))
        self.core.reset(episode_seed)
        self.other.reset(episode_seed)
        return self.core.observations()[0], self.core.info()

    def step(self, action):
        actions = np.asarray(self.other.act(self.core.episode.context()), dtype=np.int64).copy()
        actions[0] = int(action)
        self.core.step(actions)
        return (self.core.observations()[0], float(self.core.rewards[0]), self.core.terminated, self.core.truncated,
                self.core.info())

    def render(self) -> np.ndarray | None:
        return self.core.render(self.render_mode)
