"""A saved Stable-Baselines3 model as a wfmon controller (``controller=sb3 controller.model=PATH``).

The model was trained on the Gymnasium env (``wfmon/WildfireSurveillance-v0``), so it sees what the env shows
one aircraft: the DQN's belief image and its five pose scalars (:func:`wfmon.envs.core.observation_space`),
encoded here from the decision context exactly as the env encodes them. Each aircraft is one observation of a
batch, as the DQN shares its network; ``predict`` is deterministic (the greedy action of a DQN).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wfmon.control.features import DQNParams, encode_states
from wfmon.errors import UserError
from wfmon.task.decision import DecisionContext, World

ALGORITHMS = ("DQN", "PPO", "A2C", "QRDQN")


class SB3Controller:
    """Acts with a saved SB3 model's deterministic ``predict``.

    Args:
        world: the grid, the aircraft and the cameras (passed by wfmon).
        model: the ``.zip`` that ``model.save`` wrote.
        algorithm: the SB3 class that saved it (``DQN``, ``PPO``, ``A2C``; ``QRDQN`` from sb3-contrib).
        image_size, view_m, stale_scale_s: the env's observation, as when the model was trained
            (``dqn.image_size`` etc.; the defaults are the env's).
    """

    name = "sb3"

    def __init__(self, world: World, model: str, algorithm: str = "DQN", image_size: int = 50,
                 view_m: float = 1000.0, stale_scale_s: float = 60.0):
        if algorithm not in ALGORITHMS:
            raise ValueError(f"algorithm={algorithm!r}: choose one of {', '.join(ALGORITHMS)}")
        path = Path(model)
        if not path.is_file():
            raise UserError(f"controller.model={model}: no such file (a .zip written by an SB3 model's save)")
        try:
            if algorithm == "QRDQN":
                import sb3_contrib as library
            else:
                import stable_baselines3 as library
        except ImportError:
            raise UserError("controller=sb3 needs stable-baselines3: pip install 'wfmon[rl]'") from None
        try:
            self.model = getattr(library, algorithm).load(path, device="cpu")
        except Exception as exc:  # zipfile, pickle and torch raise many types for a bad file
            raise UserError(f"controller.model={model}: cannot load it as an SB3 {algorithm} "
                            f"({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})") from None
        self.world = world
        self.features = DQNParams(image_size=image_size, view_m=view_m, stale_scale_s=stale_scale_s)
        space = self.model.observation_space
        shape = getattr(space, "spaces", {}).get("image")
        if shape is None or shape.shape != (3, image_size, image_size):
            raise UserError(f"controller.model={model} was trained on observations {space}, not the env's "
                            f"image of {image_size} pixels (set controller.image_size)")

    def reset(self, seed: int) -> None:
        """Deterministic: nothing to reset."""

    def act(self, ctx: DecisionContext) -> np.ndarray:
        images, scalars = encode_states(ctx, self.world, self.features)
        obs = {"image": images, "scalars": np.clip(scalars, -1.0, 1.0)}
        actions, _ = self.model.predict(obs, deterministic=True)
        return np.asarray(actions, dtype=np.int64).reshape(len(ctx.pos_m))
