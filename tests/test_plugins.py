"""Plug-ins by ``_target_``: the out-of-tree examples under examples/plugins/ run through the commands, beside
the built-in pieces, without anything in wfmon/ knowing them; a bad plug-in fails in one line."""

import os
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from cli_run import wfmon
from PIL import Image
from tiny import TINY, dirs

from wfmon.belief import TARGETS as FILTER_TARGETS
from wfmon.belief import BeliefFilter, FilterKind
from wfmon.compose.build import make_controller_for, make_env, make_filters_for
from wfmon.compose.config import load_config
from wfmon.control import TARGETS as CONTROLLER_TARGETS
from wfmon.control import Controller, ControllerKind
from wfmon.resolve import resolve
from wfmon.task.episode import run_episode

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "plugins"
SEARCHPATH = f"hydra.searchpath=[file://{EXAMPLES / 'conf'}]"


def _built_by(target: str) -> type:
    """The class a target builds (a classmethod's class)."""
    obj = resolve(target)
    return getattr(obj, "__self__", obj)


@pytest.mark.parametrize("kind", list(ControllerKind))
def test_every_built_in_controller_is_built_from_its_target_and_is_a_controller(kind):
    _, cfg = load_config([f"controller={kind}", *TINY])
    controller = make_controller_for(cfg)
    assert isinstance(controller, Controller) and type(controller) is _built_by(CONTROLLER_TARGETS[kind])
    assert controller.name == cfg.controller.results_name  # the receding horizon's objective is the target's


@pytest.mark.parametrize("kind", [FilterKind.ekf, FilterKind.pf])
def test_every_built_in_filter_is_built_from_its_target_and_is_a_belief_filter(kind):
    _, cfg = load_config([f"filter={kind}", *TINY])
    belief = make_filters_for(cfg).belief
    assert isinstance(belief, BeliefFilter) and type(belief) is _built_by(FILTER_TARGETS[kind])
    assert make_filters_for(load_config(["filter=none", *TINY])[1]).belief is None


@pytest.fixture
def examples_importable(monkeypatch):
    """The examples' modules importable, here and in the worker processes (as PYTHONPATH would make them)."""
    monkeypatch.syspath_prepend(str(EXAMPLES))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(EXAMPLES), os.environ.get("PYTHONPATH", "")]))


@pytest.mark.slow
def test_out_of_tree_controller_sweeps_beside_the_built_ins_through_evaluate_export_plot_and_verify(tmp_path, cli):
    sweep = tmp_path / "fig3_frontier.yaml"
    sweep.write_text(f"dir: {tmp_path / 'fig3'}\n"
                     f"overrides: ['{SEARCHPATH}', seeds=5, time_limit_s=20, filter.passive_pf=true]\n"
                     "sweeps:\n  - {controller: heuristic, penalty: 'off,high'}\n"
                     "  - {controller: frontier, penalty: 'off,high'}\n")
    env = {**os.environ, "PYTHONPATH": str(EXAMPLES)}  # a user's own package, outside wfmon/
    run = wfmon("evaluate", "-q", "--sweep", str(sweep), env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "results:" in run.stdout and "20 new" in run.stdout
    sys.path.insert(0, str(EXAMPLES))
    try:
        assert cli("export", tmp_path / "fig3", "-o", tmp_path / "all.csv").returncode == 0
        episodes = pd.read_csv(tmp_path / "all.csv")
        assert episodes.groupby(["controller", "penalty"]).seed.nunique().to_dict() == {
            ("frontier", "high"): 5, ("frontier", "off"): 5, ("heuristic", "high"): 5, ("heuristic", "off"): 5}
        plot = cli("plot", tmp_path / "fig3", "--against", "heuristic")
        assert plot.returncode == 0, plot.stderr
        figures = tmp_path / "fig3" / "figures"
        assert not (figures / "fig3_extended.png").exists()  # a user's folder: the headline holds every series
        series = Image.open(figures / "fig3.png").text["Description"]
        assert "Frontier" in series and "Heuristic" in series
        comparison = (figures / "comparison.md").read_text()
        assert "| Frontier | off | 5 |" in comparison and "| Heuristic | high | 5 |" in comparison
        assert " / 5952" not in comparison and "left out: episodes of 20.0 s" in comparison  # not the paper's 300 s
        assert "+- the half-width of its 95 % t interval" in comparison and "--against CONTROLLER" in comparison
        paired = (figures / "paired.md").read_text()
        assert "| Frontier | off | 10% | heuristic off | 5 |" in paired
        assert "| Frontier | high | 10% | heuristic high | 5 |" in paired and "| Heuristic |" not in paired
        assert f"table: {figures / 'paired.md'}" in plot.stdout and f"figure: {figures / 'fig3.png'}" in plot.stdout
        checked = cli("verify", tmp_path / "fig3", "--seeds", "1")  # recomposed from the stored overrides
        assert checked.returncode == 0 and "differ" not in checked.stdout.replace("0 differ", ""), checked.stdout
    finally:
        sys.path.remove(str(EXAMPLES))


def test_filter_and_fire_model_plugins_fly_and_name_their_results(examples_importable, tmp_path, cli):
    from calm_fire import calm_fire
    from last_seen_filter import LastSeenFilter

    _, cfg = load_config([SEARCHPATH, "filter=last_seen", "fire_model=calm", "controller=frontier",
                          "time_limit_s=10"])
    env, filters = make_env(cfg), make_filters_for(cfg)
    assert isinstance(filters.belief, LastSeenFilter) and filters.passive is not None  # passive_pf: true
    metrics = run_episode(env, make_controller_for(cfg), 3, filters, cfg.reward, cfg.penalty)
    assert np.abs(env.fire.wind).max() <= 0.25 * cfg.fire.wind_max  # the plug-in's fire flew
    patchy = calm_fire(cfg.fire, np.random.default_rng(0))  # fuel in patches: neighbours alike
    assert np.corrcoef(patchy.fuel[0, :, :-1].ravel(), patchy.fuel[0, :, 1:].ravel())[0, 1] > 0.5
    assert np.isfinite(metrics.belief_map_error) and metrics.fire_cells_observed > 0
    out = tmp_path / "run"
    run = cli("evaluate", "-q", SEARCHPATH, "filter=last_seen", "fire_model=calm", "seeds=2", "time_limit_s=10",
              "evaluate.n_jobs=1", f"evaluate.dir={out}")
    assert run.returncode == 0, run.stderr
    rows = pd.read_csv(next(out.rglob("episodes.csv")))
    assert set(rows["filter"]) == {"last_seen"} and len(rows) == 2


@pytest.mark.parametrize("override, message", [
    ("controller._target_=no_such_pkg.Planner",
     "controller._target_=no_such_pkg.Planner: cannot import it (No module named 'no_such_pkg')"),
    ("controller._target_=frontier_planner.NoSuchPlanner", "controller._target_=frontier_planner.NoSuchPlanner: "
                                                          "cannot import it"),
    ("controller._target_=builtins.dict", "controller._target_=builtins.dict built a dict without reset, act"),
    ("+controller.no_such_arg=1", "controller._target_=frontier_planner.FrontierPlanner: building it failed: "
                                  "TypeError"),
    ("controller.gain=-1", "building it failed: ValueError: gain=-1 must be > 0"),
    ("controller.name=a/b", "controller.name='a/b' must be letters"),
    ("controller.name=heuristic", "controller.name=heuristic is a built-in controller's name"),
])
def test_a_bad_plugin_is_one_line_naming_its_key(examples_importable, cli, tmp_path, override, message):
    run = cli("evaluate", SEARCHPATH, "controller=frontier", override, "seeds=1", f"evaluate.dir={tmp_path}")
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], run.stderr
    assert not any(tmp_path.iterdir())  # nothing written


def test_a_fire_model_option_without_a_target_and_a_bad_aircraft_count_are_one_line(examples_importable, cli,
                                                                                   tmp_path):
    (tmp_path / "conf" / "fire_model").mkdir(parents=True)
    (tmp_path / "conf" / "fire_model" / "plain.yaml").write_text("wind_scale: 0.5\n")
    run = cli("evaluate", f"hydra.searchpath=[file://{tmp_path / 'conf'}]", "fire_model=plain", "seeds=1")
    assert run.returncode == 2 and "fire_model: a fire_model option must name a _target_" in run.stderr
    run = cli("evaluate", "aircraft.count=0", "seeds=1")
    assert run.returncode == 2 and "aircraft.count=0 must be >= 1" in run.stderr


def test_a_reward_plugin_is_the_paper_reward_at_zero_weight_and_penalises_crowding_above(examples_importable):
    from wfmon.envs import WildfireParallelEnv

    def rewards(*overrides):
        env = WildfireParallelEnv(filter="ekf", overrides=[SEARCHPATH, "time_limit_s=15", "aircraft.count=3",
                                                           *overrides])
        env.reset(seed=2)
        out = []
        while env.agents:
            _, r, *_ = env.step({a: 1 for a in env.agents})
            out.append([r[a] for a in sorted(r)])
        return np.array(out)

    paper = rewards()
    assert np.array_equal(rewards("reward_model=separation", "reward_model.separation_weight=0"), paper)
    crowded = rewards("reward_model=separation", "reward_model.min_separation_m=5000")  # always within reach
    assert (crowded < paper).all()


@pytest.mark.slow
def test_a_dqn_trains_on_plugins_resumes_and_the_reward_objective_refuses_one(examples_importable, cli, tmp_path):
    plugins = [SEARCHPATH, "reward_model=separation", "filter=last_seen", "train.checkpoint_every=50"]
    run = cli("train", "-q", *plugins, "train.samples=100", *TINY, *dirs(tmp_path))
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "policies" / "tiny.pt").is_file()
    # The checkpoint holds the plug-ins' objects (the filter, the reward): the run's own packages may be read.
    run = cli("train", *plugins, "train.samples=150", "train.overwrite=true", *TINY, *dirs(tmp_path))
    assert run.returncode == 0 and "resumed at 100 samples" in run.stdout, run.stderr
    run = cli("evaluate", SEARCHPATH, "reward_model=separation", "controller=receding_horizon_reward", "seeds=1",
              f"evaluate.dir={tmp_path / 'out'}")
    assert run.returncode == 2 and "plans on the paper's reward" in run.stderr and len(run.stderr.splitlines()) == 1
