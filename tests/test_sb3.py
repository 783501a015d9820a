"""Other RL libraries' agents as wfmon controllers, and wfmon's policies for other libraries: a Stable-Baselines3
model trained on the Gymnasium env flies through ``wfmon evaluate controller=sb3`` beside the built-ins; a DQN
policy exports to a state_dict, a torch.export program and JSON that load without wfmon."""

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch

pytest.importorskip("stable_baselines3")

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "sb3"
SHORT = ["time_limit_s=30"]


@pytest.fixture(scope="module")
def sb3_model(tmp_path_factory):
    """A tiny SB3 DQN trained by examples/sb3/train_sb3.py, saved."""
    sys.path.insert(0, str(EXAMPLES))
    try:
        from train_sb3 import train
    finally:
        sys.path.remove(str(EXAMPLES))
    path = tmp_path_factory.mktemp("sb3") / "dqn.zip"
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        model = train(200, path, seed=0, overrides=tuple(SHORT))
    finally:
        torch.set_num_threads(threads)
    return path, model


def test_the_sb3_controller_acts_as_the_model_does_on_the_envs_observations(sb3_model):
    from wfmon.compose.build import make_controller_for
    from wfmon.compose.config import load_config
    from wfmon.envs.core import SurveillanceCore

    path, model = sb3_model
    _, cfg = load_config(["controller=sb3", f"controller.model={path}", *SHORT])
    controller = make_controller_for(cfg)
    core = SurveillanceCore(cfg)
    core.reset(4)
    for _ in range(30):
        ctx = core.episode.context()
        expected = [int(model.predict(obs, deterministic=True)[0]) for obs in core.observations()]
        actions = controller.act(ctx)
        assert actions.tolist() == expected
        core.step(actions)


@pytest.mark.slow
def test_an_sb3_model_sweeps_beside_the_built_ins_through_evaluate_export_and_plot(sb3_model, cli, tmp_path):
    path, _ = sb3_model
    out = tmp_path / "sweep"
    run = cli("evaluate", "-q", "-m", "controller=sb3,heuristic", f"+controller.model={path}", "seeds=5",
              *SHORT, f"evaluate.dir={out}")
    assert run.returncode == 2 and "controller.model" in run.stderr  # the heuristic has no such key
    run = cli("evaluate", "-q", "controller=sb3", f"controller.model={path}", "seeds=5", *SHORT,
              f"evaluate.dir={out / 'sb3'}")
    assert run.returncode == 0, run.stderr
    assert cli("evaluate", "-q", "controller=heuristic", "seeds=5", *SHORT,
               f"evaluate.dir={out / 'heuristic'}").returncode == 0
    assert cli("export", out, "-o", tmp_path / "all.csv").returncode == 0
    rows = pd.read_csv(tmp_path / "all.csv")
    assert rows.groupby("controller").seed.nunique().to_dict() == {"heuristic": 5, "sb3": 5}
    assert cli("plot", out).returncode == 0
    from wfmon.analysis.figures import fig3_figure
    from wfmon.analysis.results import gather, summarise

    fig = fig3_figure(summarise(gather(out).drop(columns="_dir")), extended=True)
    assert "Stable-Baselines3 model" in [t.get_text() for legend in fig.legends for t in legend.get_texts()]


def test_a_bad_sb3_model_is_one_line(cli, tmp_path):
    (tmp_path / "bad.zip").write_bytes(b"not a zip")
    for override, message in [(f"controller.model={tmp_path / 'bad.zip'}", "cannot load it as an SB3 DQN"),
                              (f"controller.model={tmp_path / 'none.zip'}", "no such file"),
                              ("controller.algorithm=SAC", "algorithm='SAC': choose one of")]:
        model = [] if override.startswith("controller.model") else [f"controller.model={tmp_path / 'bad.zip'}"]
        run = cli("evaluate", "controller=sb3", override, *model, "seeds=1", f"evaluate.dir={tmp_path / 'out'}")
        assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1 and message in run.stderr, run.stderr
    run = cli("evaluate", "controller=sb3", "seeds=1")
    assert run.returncode == 2 and "controller.model must be set" in run.stderr


def test_an_exported_policy_loads_without_wfmon_and_computes_the_same_q_values(cli, tmp_path):
    from wfmon.control.dqn import load_policy

    policy = Path("results/policies/dqn_ekf_high.pt")
    run = cli("export-policy", policy, "-o", tmp_path)
    assert run.returncode == 0, run.stderr
    network, params, _ = load_policy(policy)
    description = json.loads((tmp_path / "dqn_ekf_high.json").read_text())
    assert description["network"]["image_size"] == params.image_size
    assert description["inputs"]["images"]["shape"] == ["B", 3, params.image_size, params.image_size]
    exported = torch.export.load(tmp_path / "dqn_ekf_high.pt2").module()
    state = torch.load(tmp_path / "dqn_ekf_high.state_dict.pt", weights_only=True)
    assert set(state) == set(network.state_dict())
    rng = np.random.default_rng(0)
    images = torch.from_numpy(rng.integers(0, 256, (6, 3, params.image_size, params.image_size), dtype=np.uint8))
    scalars = torch.from_numpy(rng.uniform(-1, 1, (6, 5)).astype(np.float32))
    with torch.inference_mode():
        assert torch.allclose(exported(images, scalars), network(images, scalars))
        assert torch.allclose(exported(images[:1], scalars[:1]), network(images[:1], scalars[:1]))  # any batch
    assert cli("export-policy", tmp_path / "missing.pt", "-o", tmp_path).returncode == 2
