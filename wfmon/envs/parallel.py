"""The two-aircraft task as a PettingZoo ``ParallelEnv``: every aircraft is an agent."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from wfmon.envs.core import RENDER_MODES, SurveillanceCore, check_render_mode, env_config, observation_space


class WildfireParallelEnv(ParallelEnv):
    """Wildfire surveillance by N aircraft (default 2), each an agent choosing its bank.

    ## Agents
    ``aircraft_0`` .. ``aircraft_{N-1}``; all act at every decision (0.5 s of flight).

    ## Action Space
    ``Discrete(2)`` per agent: 0 banks -5 deg, 1 banks +5 deg (within +-50 deg).

    ## Observation Space
    Per agent, a ``Dict``: ``image``, ``(3, S, S)`` uint8, the belief map around the
    aircraft rotated to its heading (believed burning, time since last seen, ever
    believed burning; S = ``dqn.image_size``, 50), and ``scalars``, ``(5,)`` float32
    in [-1, 1] (distance, bearing and heading of the nearest other aircraft, own
    bank, its bank). These are the DQN controller's inputs.

    ## Rewards
    The paper's per-aircraft reward: newly believed-burning cells seen, a proximity
    cost, and the configured penalty per believed-burning cell flown over.

    ## Episode End
    All agents terminate together when the fire reaches the grid's edge or burns
    out (no cell burns), and are truncated together when the flight time limit
    (300 s) passes first. The last ``infos`` carry the harness's metrics of the
    episode (``infos[a]["metrics"]``); a metric the episode cannot measure (the
    wind error without a particle filter, the passive filter's map error) is
    absent rather than NaN, so that equal episodes have equal infos.

    Args:
        filter: the belief filter, ``"ekf"`` or ``"pf"``.
        penalty: the over-fire penalty level (``conf/penalty``: off, low, high, max).
        overrides: further Hydra-style overrides of ``conf/``, e.g. ``["camera.error_rate=0.35"]``.
        passive_pf: run a particle filter beside an EKF belief, for the final ``wind_error``.
        render_mode: None or ``"rgb_array"`` (the true fire with the aircraft).

    ``reset(seed=s)`` flies the episode of seed ``s``, the one ``wfmon simulate seed=s`` flies.
    """

    metadata = {"name": "wildfire_surveillance_v0", "render_modes": RENDER_MODES, "render_fps": 4}

    def __init__(self, filter: str = "ekf", penalty: str = "off", overrides: Sequence[str] = (),
                 passive_pf: bool = False, render_mode: str | None = None):
        self.render_mode = check_render_mode(render_mode)
        self.core = SurveillanceCore(env_config(filter, penalty, overrides), passive_pf)
        self.possible_agents = [f"aircraft_{i}" for i in range(self.core.n_aircraft)]
        self.agents: list[str] = []
        # One space object per agent, returned by every call (so that seeding a space sticks).
        self._observation_spaces = {a: observation_space(self.core.cfg) for a in self.possible_agents}
        self._action_spaces = {a: spaces.Discrete(2) for a in self.possible_agents}
        self._rng = np.random.default_rng()

    def observation_space(self, agent: str) -> spaces.Space:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        return self._action_spaces[agent]

    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        episode_seed = seed if seed is not None else int(self._rng.integers(2**31 - 1))
        self.core.reset(episode_seed)
        self.agents = list(self.possible_agents)
        info = self.core.info()
        return self._observations(), {a: dict(info) for a in self.agents}

    def step(self, actions: dict[str, int]):
        if not self.agents:
            raise RuntimeError("step() after the episode ended; call reset()")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"no action for {', '.join(missing)}")
        self.core.step(np.array([int(actions[a]) for a in self.possible_agents]))
        agents = self.agents
        observations = self._observations()
        rewards = {a: float(r) for a, r in zip(agents, self.core.rewards)}
        terminated = {a: self.core.terminated for a in agents}
        truncated = {a: self.core.truncated for a in agents}
        info = self.core.info()
        infos = {a: dict(info) for a in agents}
        if self.core.episode.env.done:
            self.agents = []
        return observations, rewards, terminated, truncated, infos

    def render(self) -> np.ndarray | None:
        return self.core.render(self.render_mode)

    def close(self) -> None:
        pass

    def _observations(self) -> dict[str, dict[str, np.ndarray]]:
        return dict(zip(self.possible_agents, self.core.observations()))


def parallel_env(**kwargs) -> WildfireParallelEnv:
    """PettingZoo's conventional constructor: ``wfmon.envs.parallel_env(filter="pf", penalty="low")``."""
    return WildfireParallelEnv(**kwargs)
