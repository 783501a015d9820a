"""What both RL interfaces share: a config, one :class:`~wfmon.task.episode.Episode`, and its observations.

The episode is the same object the CLI's evaluation and training loops step, so
the fire, the aircraft, the cameras, the filters and the reward are the CLI's own;
this module only turns its decision contexts into observation arrays.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from gymnasium import spaces

from wfmon.belief import FilterKind
from wfmon.compose.build import filter_choice, make_episode, make_world
from wfmon.compose.config import Config, ConfigError, load_config
from wfmon.control.features import N_SCALARS, encode_states
from wfmon.task.episode import Episode
from wfmon.task.render import TERRAIN_CMAP, bare_cells, fire_state_image

BELIEF_FILTERS = (FilterKind.ekf.value, FilterKind.pf.value)
RENDER_MODES = ["rgb_array"]


def check_render_mode(render_mode: str | None) -> str | None:
    """``render_mode`` if the envs can draw it (raises ValueError naming it otherwise)."""
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(f"render_mode={render_mode!r}: choose None or one of {', '.join(RENDER_MODES)}")
    return render_mode


def env_config(filter: str, penalty: str, overrides: Sequence[str] = ()) -> Config:
    """The typed config of an env: ``conf/`` with ``filter=``, ``penalty=`` and Hydra-style ``overrides``.

    Raises:
        ConfigError: a filter other than ``ekf`` or ``pf``, or a bad override (the message names the key).
    """
    if filter not in BELIEF_FILTERS:
        raise ConfigError(f"filter={filter!r}: the env needs a belief map; choose one of {', '.join(BELIEF_FILTERS)}")
    _, cfg = load_config([f"filter={filter}", f"penalty={penalty}", *overrides])
    return cfg


def observation_space(cfg: Config) -> spaces.Dict:
    """One aircraft's observation: the DQN's belief image and its five pose scalars."""
    size = cfg.dqn.image_size
    return spaces.Dict({
        "image": spaces.Box(0, 255, (cfg.dqn.channels, size, size), np.uint8),
        "scalars": spaces.Box(-1.0, 1.0, (N_SCALARS,), np.float32),
    })


def metrics_info(metrics: dict[str, float]) -> dict[str, float]:
    """The metrics that have a value: those the episode could not measure are left out.

    The harness writes an unmeasured metric (``passive_map_error`` without a
    passive particle filter, ``wind_error`` without any, ...) as NaN, an empty
    CSV field. An info dict leaves it out instead: NaN is not equal to itself, so
    infos holding it would differ from themselves, and PettingZoo's seed test and
    any ``==`` on infos would fail on identical episodes.

    Args:
        metrics: :meth:`~wfmon.task.metrics.EpisodeMetrics.as_dict`.
    """
    return {k: v for k, v in metrics.items() if not (isinstance(v, float) and math.isnan(v))}


class SurveillanceCore:
    """One episode of the configured world, filters, reward and penalty, stepped by decision.

    Args:
        cfg: the typed config (:func:`env_config`).
        passive_pf: also run a particle filter beside an EKF belief (only the final
            ``wind_error`` metric needs it; it doubles the cost of a step).
    """

    def __init__(self, cfg: Config, passive_pf: bool = False):
        self.cfg = cfg
        self.world = make_world(cfg)
        self.filter_choice = filter_choice(cfg, passive_pf)  # make_filters: only beside an EKF or a plug-in
        self.n_aircraft = cfg.aircraft.count
        self.episode: Episode | None = None
        self.seed: int | None = None

    def reset(self, seed: int) -> None:
        self.episode = make_episode(self.cfg, self.filter_choice)
        self.episode.reset(seed)
        self.seed = seed

    def step(self, actions: np.ndarray) -> None:
        self.episode.step(np.asarray(actions, dtype=np.int64))

    @property
    def terminated(self) -> bool:
        """The fire is over: it reached the grid's edge or burnt out (no cell burns)."""
        return self.episode.env.terminated

    @property
    def truncated(self) -> bool:
        """The flight time limit passed."""
        return self.episode.env.truncated

    @property
    def rewards(self) -> np.ndarray:
        """``(N,)`` each aircraft's reward for the last decision (zeros after ``reset``)."""
        return self.episode.last_rewards

    def observations(self) -> list[dict[str, np.ndarray]]:
        """Each aircraft's observation (see :func:`observation_space`)."""
        images, scalars = encode_states(self.episode.context(), self.world, self.cfg.dqn)
        scalars = np.clip(scalars, -1.0, 1.0)  # float32 rounding at the bank limit
        return [{"image": images[i], "scalars": scalars[i]} for i in range(self.n_aircraft)]

    def info(self) -> dict:
        """The episode seed and, once the episode has ended, the harness's metrics of it (see :func:`metrics_info`)."""
        out: dict = {"episode_seed": self.seed, "time_s": self.episode.env.time_s}
        if self.episode.env.done:
            out["metrics"] = metrics_info(self.episode.result().as_dict())
        return out

    def render(self, render_mode: str | None) -> np.ndarray | None:
        """The envs' ``render()``: an ``rgb_array`` frame once an episode has begun, else None."""
        return self.render_rgb() if render_mode == "rgb_array" and self.episode is not None else None

    def render_rgb(self) -> np.ndarray:
        """``(H, W, 3)`` uint8: the true fire (fuel, burning, burnt out), north up, aircraft cells in white."""
        env = self.episode.env
        state = fire_state_image(env.burning, env.fire.fuel[0], bare_cells(env.fire))
        rgb = (TERRAIN_CMAP(state)[..., :3] * 255).astype(np.uint8)  # integer states index the colour list
        rows, cols = self.cfg.fire.shape
        cells = np.floor(env.aircraft.pos_m / self.cfg.fire.cell_m).astype(int)
        for col, row in cells:
            if 0 <= row < rows and 0 <= col < cols:
                rgb[max(row - 1, 0) : row + 2, max(col - 1, 0) : col + 2] = 255
        return rgb[::-1].copy()  # row 0 is the south edge
