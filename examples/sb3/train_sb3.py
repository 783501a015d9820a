"""Train a Stable-Baselines3 DQN on wfmon's Gymnasium env, save it, and fly it with ``controller=sb3``.

    python examples/sb3/train_sb3.py --steps 20000 --out outputs/sb3/dqn_ekf_off.zip
    wfmon evaluate controller=sb3 controller.model=outputs/sb3/dqn_ekf_off.zip evaluate.dir=outputs/sb3/eval/sb3
    wfmon evaluate controller=heuristic evaluate.dir=outputs/sb3/eval/heuristic    # beside a built-in one
    wfmon plot outputs/sb3/eval

The env (``wfmon/WildfireSurveillance-v0``) is aircraft 0's seat; the other aircraft flies the heuristic.
Under ``controller=sb3`` every aircraft acts with the model, as wfmon's DQN shares its network. The budget
here is tiny next to the paper's 1,000,000 samples: this shows the plumbing, not a good policy.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
from stable_baselines3 import DQN

import wfmon.envs  # noqa: F401  (registers the env)
from wfmon.envs import ENV_ID


def train(steps: int, out: Path, seed: int = 0, overrides: tuple[str, ...] = ()) -> DQN:
    """An SB3 DQN trained ``steps`` environment steps, saved to ``out``."""
    env = gym.make(ENV_ID, filter="ekf", penalty="off", overrides=list(overrides))
    model = DQN("MultiInputPolicy", env, buffer_size=min(50_000, steps), learning_starts=min(1000, steps // 2),
                batch_size=32, train_freq=4, target_update_interval=500, seed=seed, device="cpu")
    model.learn(total_timesteps=steps)
    out.parent.mkdir(parents=True, exist_ok=True)
    model.save(out)
    return model


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("outputs/sb3/dqn_ekf_off.zip"))
    parser.add_argument("overrides", nargs="*", help="wfmon config overrides for the env (time_limit_s=60 ...)")
    args = parser.parse_args()
    train(args.steps, args.out, args.seed, tuple(args.overrides))
    print(f"model: {args.out}")


if __name__ == "__main__":
    main()
