"""What the repository ships works as shipped: every committed policy flies (every sweep file composes:
tests/test_harness.py)."""

from __future__ import annotations

import functools
from pathlib import Path

import pytest

from wfmon.compose.build import make_env, make_filters_for, make_world
from wfmon.compose.config import load_config
from wfmon.control.dqn import DQNController, load_policy
from wfmon.task.episode import Episode

ROOT = Path(__file__).resolve().parent.parent
POLICIES = sorted(p for p in (ROOT / "results" / "policies").rglob("*.pt"))


def test_the_repository_ships_policies():
    assert len(POLICIES) >= 20  # the paper's grid and the front, two training seeds, and the ablations


@functools.cache
def first_decision(image_size: int):
    """The world and the first decision's context of seed 0, for policies of this input size."""
    _, cfg = load_config([f"dqn.image_size={image_size}", "time_limit_s=10"])
    episode = Episode(make_env(cfg), make_filters_for(cfg), cfg.reward, cfg.penalty)
    episode.reset(0)
    return make_world(cfg), episode.context()


@pytest.mark.parametrize("path", POLICIES, ids=[str(p.relative_to(ROOT / "results" / "policies")) for p in POLICIES])
def test_every_committed_policy_loads_and_flies_a_decision(path):
    """Each policy file loads with its own network and, on an episode's first decision, gives one bank action
    of {0, 1} per aircraft."""
    _, params, _ = load_policy(path)
    world, ctx = first_decision(params.image_size)
    actions = DQNController.load(path, world).act(ctx)
    assert actions.shape == (world.aircraft.count,) and set(actions.tolist()) <= {0, 1}


def test_every_package_under_wfmon_is_listed_for_the_wheel():
    import tomllib

    from setuptools import find_packages

    root = Path(__file__).resolve().parents[1]
    listed = set(tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {p for p in find_packages(str(root), include=["wfmon", "wfmon.*"])}
    assert found - listed == set()  # a package left out of the list is left out of a built wheel
    assert "wfmon.conf" in listed
