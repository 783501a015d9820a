"""Figures: the training curve (the paper's Pareto plots arrive with the harness)."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from wfmon.files import atomic_write  # noqa: E402


def plot_training_curve(curve, path: str | os.PathLike) -> Path:
    """Episode return (and its rolling mean), loss and epsilon against samples; written atomically."""
    fig, (ax_r, ax_l) = plt.subplots(2, 1, figsize=(7, 6), sharex=True, constrained_layout=True)
    ax_r.plot(curve.samples, curve.return_mean, ".", ms=3, alpha=0.35, color="#1565c0", label="episode")
    window = max(1, len(curve) // 20)
    ax_r.plot(curve.samples, curve.return_mean.rolling(window, min_periods=1).mean(), color="#0d47a1",
              label=f"mean of {window}")
    ax_r.set_ylabel("return (mean over aircraft)")
    ax_r.legend(fontsize=8)
    ax_e = ax_r.twinx()
    ax_e.plot(curve.samples, curve.epsilon, color="0.6", lw=1)
    ax_e.set_ylabel("epsilon", color="0.5")
    ax_e.set_ylim(0, 1.05)
    ax_l.plot(curve.samples, curve.loss, color="#c62828")
    ax_l.set_ylabel("Huber loss (last 200 updates)")
    ax_l.set_xlabel("samples")
    ax_l.set_yscale("log")
    path = Path(path)
    with atomic_write(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=100)
    plt.close(fig)
    return path
