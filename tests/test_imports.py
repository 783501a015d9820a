"""Torch is imported only where a network flies or is read: each command in a subprocess, its ``sys.modules`` seen."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
POLICY = ROOT / "results" / "policies" / "dqn_ekf_off.pt"
FAST = ["time_limit_s=5", "filter.passive_pf=false"]

PROBE = """
import atexit, sys
atexit.register(lambda: print("torch loaded" if "torch" in sys.modules else "torch not loaded", file=sys.stderr))
from wfmon.cli.main import main
sys.argv = ["wfmon", *sys.argv[1:]]
main()
"""


def torch_loaded(*args: str, cwd: Path) -> bool:
    """Run ``wfmon ARGS`` in a fresh interpreter; whether torch was in its ``sys.modules`` when it ended."""
    done = subprocess.run([sys.executable, "-c", PROBE, *args], capture_output=True, text=True, cwd=cwd, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    last = done.stderr.strip().splitlines()[-1]
    assert last in ("torch loaded", "torch not loaded"), done.stderr[-2000:]
    return last == "torch loaded"


@pytest.mark.slow  # seven interpreters, one episode each at most
def test_torch_is_imported_only_where_a_network_flies(tmp_path):
    runs = tmp_path / "runs"
    evaluate = ["evaluate", "-q", "controller=heuristic", "seeds=2", "evaluate.n_jobs=1", f"evaluate.dir={runs}", *FAST]
    assert not torch_loaded(*evaluate, cwd=tmp_path)
    assert not torch_loaded("simulate", "-q", "controller=random", f"out_dir={tmp_path / 'sim'}", "render.gif=false",
                            *FAST, cwd=tmp_path)
    assert not torch_loaded("export", str(runs), "-o", str(tmp_path / "all.csv"), cwd=tmp_path)
    assert not torch_loaded("plot", str(runs), cwd=tmp_path)
    assert not torch_loaded("verify", "-q", str(runs), cwd=tmp_path)
    assert not torch_loaded("--help", cwd=tmp_path)
    # the probe sees torch where it is needed: a dqn job reads and flies its policy
    assert torch_loaded("evaluate", "-q", "controller=dqn", f"controller.policy={POLICY}", "seeds=1",
                        "evaluate.n_jobs=1", f"evaluate.dir={tmp_path / 'dqn'}", *FAST, cwd=tmp_path)
