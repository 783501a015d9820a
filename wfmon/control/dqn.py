"""The deep Q-network controller (paper Sec. III): its network and a trained policy file.

The state it sees is :mod:`wfmon.control.features`. Network: convolutions with max-pooling on the image,
fully connected layers on the scalars, concatenated, two more fully connected layers, two outputs (the Q
values of bank -5 deg and +5 deg). Each convolution is pooled before its ReLU:
the same function as ReLU then pooling (both are monotone, so they commute,
gradients included), with a quarter of the ReLU's work; the ReLUs work in
place (the same values, one buffer fewer per layer).
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch
from torch import nn

from wfmon.control.features import N_SCALARS, DQNParams, encode_states
from wfmon.errors import PolicyError, first_line
from wfmon.files import atomic_write
from wfmon.paths import find_input, where_looked
from wfmon.task.decision import DecisionContext, World


class QNetwork(nn.Module):
    """Q(s, .) for the two bank actions."""

    def __init__(self, params: DQNParams):
        super().__init__()
        layers: list[nn.Module] = []
        channels = params.channels
        for _ in range(params.conv_layers):
            layers += [nn.Conv2d(channels, params.conv_filters, 3, padding=1), nn.MaxPool2d(2), nn.ReLU(inplace=True)]
            channels = params.conv_filters
        side = params.image_size
        for _ in range(params.conv_layers):
            side //= 2
        self.image = nn.Sequential(*layers, nn.Flatten(), nn.Linear(channels * side * side, params.image_dense),
                                   nn.ReLU(inplace=True))
        self.scalars = nn.Sequential(nn.Linear(N_SCALARS, params.scalar_dense), nn.ReLU(inplace=True),
                                     nn.Linear(params.scalar_dense, params.scalar_dense), nn.ReLU(inplace=True))
        self.head = nn.Sequential(nn.Linear(params.image_dense + params.scalar_dense, params.head_dense),
                                  nn.ReLU(inplace=True),
                                  nn.Linear(params.head_dense, params.head_dense), nn.ReLU(inplace=True),
                                  nn.Linear(params.head_dense, 2))
        # Channels-last convolutions and pooling: about 30 % less time per update on CPU, same function.
        self.to(memory_format=torch.channels_last)

    def forward(self, images: torch.Tensor, scalars: torch.Tensor) -> torch.Tensor:
        """``images`` (B, 3, S, S) uint8 or float in [0, 1]; ``scalars`` (B, 5) -> (B, 2)."""
        if images.dtype == torch.uint8:
            images = images.float() / 255.0
        images = images.contiguous(memory_format=torch.channels_last)
        return self.head(torch.cat([self.image(images), self.scalars(scalars)], dim=1))


POLICY_FORMAT = "wfmon-dqn-policy/1"


def save_policy(path: str | os.PathLike, network: QNetwork, params: DQNParams, meta: dict) -> Path:
    """Write a trained policy atomically: weights, network params, and ``meta`` (config, samples, version)."""
    path = Path(path)
    with atomic_write(path, "wb") as handle:
        torch_save({"format": POLICY_FORMAT, "state_dict": network.state_dict(), "dqn": asdict(params),
                    "meta": meta}, handle)
    return path


def torch_save(blob, handle) -> None:
    """``torch.save`` that lets a full disk's OSError out: torch's zip writer, closing after a failed write, raises
    a RuntimeError ("unexpected pos") in its place."""
    try:
        torch.save(blob, handle)
    except RuntimeError as exc:
        if isinstance(exc.__context__, OSError):
            raise exc.__context__ from None
        raise


def damaged_member(path: Path) -> str:
    """Why a torch file does not read whole: the first member whose bytes fail its CRC-32, or an archive cut short;
    "" when every member checks (or the file cannot be opened: :func:`torch.load` then says why)."""
    import zipfile

    if not Path(path).is_file():
        return ""
    try:
        with zipfile.ZipFile(path) as archive:
            bad = archive.testzip()
    except zipfile.BadZipFile as exc:
        return f"not a whole zip archive ({first_line(exc)}; cut short or overwritten)"
    except Exception as exc:  # a flipped flag byte: zipfile raises RuntimeError, NotImplementedError, ...
        return f"its zip directory does not read ({type(exc).__name__}: {first_line(exc)})"
    return f"its member {bad} fails its CRC-32 checksum (flipped bytes)" if bad else ""


def read_torch_file(path: Path, file_format: str, noun: str, kind: str, device: str = "cpu") -> dict:
    """A policy or checkpoint file read with ``weights_only=True``: its dict, checked to be of ``file_format``.

    Every member of the file (a zip archive) is first checked against its stored CRC-32: torch reads a file whose
    bytes were flipped without a word, and would fly or resume different weights.

    Raises:
        PolicyError: ``cannot read <noun> <path>: ...``, ``<noun> <path> is damaged: ...`` or ``<path> is not a
            wfmon <kind>``.
    """
    damage = damaged_member(path)
    if damage:
        raise PolicyError(f"{noun} {path} is damaged: {damage}")
    try:
        blob = torch.load(path, map_location=device, weights_only=True)
    except Exception as exc:  # torch raises many types for a corrupt file
        raise PolicyError(f"cannot read {noun} {path}: {type(exc).__name__}: {first_line(exc)}") from exc
    if not isinstance(blob, dict) or blob.get("format") != file_format:
        raise PolicyError(f"{path} is not a wfmon {kind}")
    return blob


def load_policy(path: str | os.PathLike) -> tuple[QNetwork, DQNParams, dict]:
    """Read a policy written by :func:`save_policy` (``weights_only=True``).

    Raises:
        PolicyError: the file is missing, unreadable, not a policy, or its weights do not fit its network.
    """
    if not str(path):
        raise PolicyError("policy file not found: the path is empty")
    found = find_input(path)  # under the working folder, else the project's (the committed policies)
    if found is None:
        raise PolicyError(f"policy file not found: {path} ({where_looked(path)})")
    path = found
    blob = read_torch_file(path, POLICY_FORMAT, "policy", "DQN policy")
    try:
        params = DQNParams(**blob["dqn"])
        network = QNetwork(params)
        network.load_state_dict(blob["state_dict"])
    except (TypeError, ValueError, RuntimeError, KeyError) as exc:
        raise PolicyError(f"policy {path} does not match its network: {first_line(exc)}") from exc
    network.eval()
    return network, params, blob.get("meta", {})


class DQNController:
    """Acts greedily on a trained Q-network; both aircraft share it."""

    name = "dqn"

    def __init__(self, network: QNetwork, params: DQNParams, world: World, meta: dict | None = None):
        self.network, self.params, self.world, self.meta = network, params, world, meta or {}

    @classmethod
    def load(cls, policy: str | os.PathLike, world: World) -> DQNController:
        """``controller=dqn``'s ``_target_``: the network of the ``policy`` file, greedy."""
        network, params, meta = load_policy(policy)
        return cls(network, params, world, meta)

    def reset(self, seed: int) -> None:
        """Greedy: nothing to reset."""

    def q_values(self, ctx: DecisionContext) -> np.ndarray:
        images, scalars = encode_states(ctx, self.world, self.params)
        with torch.inference_mode():
            return self.network(torch.from_numpy(images), torch.from_numpy(scalars)).numpy()

    def act(self, ctx: DecisionContext) -> np.ndarray:
        return self.q_values(ctx).argmax(1)


EXPORT_FORMAT = "wfmon-dqn-export/1"


def describe_policy(params: DQNParams, meta: dict) -> dict:
    """What a reader of an exported policy needs to feed it: inputs, outputs and how the network was built."""
    return {
        "format": EXPORT_FORMAT,
        "network": asdict(params),
        "inputs": {
            "images": {"shape": ["B", 3, params.image_size, params.image_size], "dtype": "uint8",
                       "meaning": "the belief map around the aircraft, a view_m square centred on it and rotated "
                                  "to its heading (rows: forward, columns: to the left), max-pooled to "
                                  f"{params.view_m / params.image_size:g} m a pixel; channels: believed burning, "
                                  "time since last seen / stale_scale_s (capped at 1), ever believed burning; "
                                  "0 outside the grid; 255 = 1.0",
                       "view_m": params.view_m, "stale_scale_s": params.stale_scale_s},
            "scalars": {"shape": ["B", 5], "dtype": "float32",
                        "meaning": ["distance to the nearest other aircraft / 1000 m (capped at 1; 1 alone)",
                                    "its bearing relative to our heading / pi",
                                    "its heading relative to ours / pi", "our bank / bank limit",
                                    "its bank / bank limit"]},
        },
        "outputs": {"shape": ["B", 2], "meaning": "Q values of action 0 (bank -5 deg) and 1 (bank +5 deg); "
                                                  "the policy takes the argmax"},
        "meta": {k: v for k, v in meta.items() if isinstance(v, (str, int, float, bool))},
    }


def export_policy(path: str | os.PathLike, out_dir: str | os.PathLike) -> list[Path]:
    """A policy file as three files others load without wfmon: ``<name>.state_dict.pt`` (plain tensors,
    ``torch.load(..., weights_only=True)``), ``<name>.pt2`` (the network as a ``torch.export`` program, any batch
    size: ``torch.export.load(path).module()(images, scalars)``) and ``<name>.json`` (the inputs, outputs and
    network). TorchScript is not written: this torch deprecates it for ``torch.export``.

    Raises:
        PolicyError: the policy file is missing, unreadable or not a policy.
    """
    network, params, meta = load_policy(path)
    out, name = Path(out_dir), Path(path).stem
    out.mkdir(parents=True, exist_ok=True)
    written = [out / f"{name}.state_dict.pt", out / f"{name}.pt2", out / f"{name}.json"]
    with atomic_write(written[0], "wb") as handle:
        torch.save(network.state_dict(), handle)
    images = torch.zeros((2, 3, params.image_size, params.image_size), dtype=torch.uint8)
    batch = torch.export.Dim("batch", min=1, max=65536)
    network.to(memory_format=torch.contiguous_format)  # plain weights: a reader on any device loads them whole
    program = torch.export.export(network, (images, torch.zeros((2, 5))), dynamic_shapes=({0: batch}, {0: batch}))
    with atomic_write(written[1], "wb") as handle:
        torch.export.save(program, handle)
    with atomic_write(written[2]) as handle:
        json.dump(describe_policy(params, meta), handle, indent=1)
    return written
