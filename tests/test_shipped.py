"""What the repository ships works as shipped: every committed policy flies (every sweep file composes:
tests/test_harness.py)."""

from __future__ import annotations

import functools
import importlib.util
import os
import shutil
import subprocess
import sys
import zipfile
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


SOURCES = ("pyproject.toml", "setup.py", "README.md", "wfmon", "conf")
"""What a wheel is built from."""


def _can_build_here() -> bool:
    """Whether this environment's setuptools builds a wheel by itself (70.1 on, or with the `wheel` package):
    the test extra asks for one, so that the build needs no download."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        major, minor = (int(p) for p in version("setuptools").split(".")[:2])
    except (PackageNotFoundError, ValueError):
        return False
    return (major, minor) >= (70, 1) or importlib.util.find_spec("wheel") is not None


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel ``pip wheel`` builds from a copy of the checkout's sources (the build's leftovers stay out of it)."""
    src = tmp_path_factory.mktemp("src")
    for name in SOURCES:
        copy = shutil.copytree if (ROOT / name).is_dir() else shutil.copy2
        copy(ROOT / name, src / name, **({"ignore": shutil.ignore_patterns("__pycache__")} if copy is shutil.copytree
                                         else {}))
    out = tmp_path_factory.mktemp("dist")
    isolation = ["--no-build-isolation"] if _can_build_here() else []  # else pip's isolated build (a download)
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", str(src), "--no-deps", "-q", "-w", str(out),
                           *isolation], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    (built,) = out.glob("wfmon-*.whl")
    return built


@pytest.mark.slow  # a build of the wheel: some 10 s
def test_the_wheel_carries_every_module_and_every_config(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    modules = {p.relative_to(ROOT).as_posix() for p in (ROOT / "wfmon").rglob("*.py")}
    configs = {"wfmon/conf/" + p.relative_to(ROOT / "conf").as_posix() for p in (ROOT / "conf").rglob("*.yaml")}
    assert modules and configs and modules - names == set() and configs - names == set()


@pytest.mark.slow  # a fresh virtual environment and two commands in it: some 30 s
def test_the_wheel_installed_in_a_fresh_environment_runs_from_outside_the_checkout(wheel, tmp_path):
    """Installed as a user installs it (not editable), the command runs ``--help`` and a short simulate from a
    folder outside the checkout, on its own copy: the dependencies are this environment's, read-only."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    proc = subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps", "-q",
                           str(wheel)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    # this environment's packages for the dependencies: a plain path, so that its .pth files (an editable
    # wfmon's among them) are not read
    site = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                          capture_output=True, text=True, check=True).stdout.strip()
    deps = [p for p in sys.path if p.endswith("site-packages")]
    (Path(site) / "dependencies.pth").write_text("\n".join(deps) + "\n")
    work = tmp_path / "work"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "WFMON_HOME")}
    where = subprocess.run([str(python), "-c", "import wfmon; print(wfmon.__file__)"], cwd=work, env=env,
                           capture_output=True, text=True, check=True).stdout.strip()
    assert Path(where).is_relative_to(venv), where  # the wheel's copy, not the checkout's
    command = venv / "bin" / "wfmon"
    help_ = subprocess.run([str(command), "--help"], cwd=work, env=env, capture_output=True, text=True)
    assert help_.returncode == 0 and "simulate" in help_.stdout, help_.stderr
    run = subprocess.run([str(command), "simulate", "controller=heuristic", "time_limit_s=10"], cwd=work, env=env,
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "fire cells observed" in run.stdout
