"""Hydra's own flags after wfmon's commands, the override help and shell completion (in-process CLI)."""

from importlib.resources import files

import pytest
import yaml


@pytest.mark.parametrize("command", ["simulate", "train", "evaluate"])
def test_cfg_job_prints_the_composed_config_and_runs_nothing(cli, command, tmp_path):
    out = tmp_path / "never"
    run = cli(command, "--cfg", "job", "fire.size=50", "controller=heuristic", f"out_dir={out}",
              f"evaluate.dir={out}", f"train.run_dir={out}", f"train.policy_dir={out}")
    assert run.returncode == 0, run.stderr
    cfg = yaml.safe_load(run.stdout)
    assert cfg["fire"]["size"] == 50 and cfg["controller"]["kind"] == "heuristic" and "hydra" not in cfg
    assert not out.exists()


def test_cfg_package_and_resolve_pick_and_resolve_a_node(cli):
    run = cli("simulate", "--package", "fire", "-c", "job", "fire.wind_max=0.5")
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("# @package fire\n") and yaml.safe_load(run.stdout)["wind_max"] == 0.5
    # Plain Hydra cannot resolve hydra.run.dir: ${evaluate.dir} from the hydra node alone; this does.
    run = cli("evaluate", "--cfg=hydra", "--resolve", "evaluate.dir=results/x")
    assert run.returncode == 0, run.stderr
    assert yaml.safe_load(run.stdout)["hydra"]["run"]["dir"] == "results/x"
    both = yaml.safe_load(cli("train", "--resolve", "--cfg", "all").stdout)
    assert {"hydra", "fire", "train"} <= set(both)


def test_cfg_under_multirun_shows_each_job(cli):
    run = cli("evaluate", "-m", "--cfg", "job", "--package", "controller", "controller=random,heuristic")
    assert run.returncode == 0, run.stderr
    assert "# job 1 of 2: controller=random" in run.stdout and "# job 2 of 2: controller=heuristic" in run.stdout
    assert "kind: heuristic" in run.stdout


def test_info_prints_hydra_s_defaults_list(cli):
    run = cli("evaluate", "--info", "defaults", "controller=heuristic")
    assert run.returncode == 0, run.stderr
    assert "Defaults List" in run.stdout and "controller/heuristic" in run.stdout


@pytest.mark.parametrize("args, named", [
    (["--cfg", "jobs"], "--cfg 'jobs'"),
    (["--cfg"], "--cfg needs a value"),
    (["--resolve"], "--resolve"),
    (["--cfg", "job", "--package", "nope"], "--package nope"),
    (["-m", "seed=1,2"], "-m"),
    (["--bogus"], "unknown option '--bogus'"),
    (["--cfg", "job", "bad_key=3"], "bad_key"),
    (["-sc", "install=tcsh"], "install=SHELL"),
])
def test_a_bad_hydra_flag_is_one_line_and_exit_2(cli, args, named):
    run = cli("simulate", *args)
    assert run.returncode == 2 and named in run.stderr, run.stderr
    assert len(run.stderr.strip().splitlines()) == 1 and run.stderr.startswith("error: ")


@pytest.mark.parametrize("command", ["simulate", "train", "evaluate"])
def test_help_shows_the_override_syntax_every_group_s_options_and_its_examples(cli, command):
    text = " ".join(cli(command, "--help").stdout.split())
    assert "Overrides (Hydra's syntax): key=value" in text and "--cfg job|hydra|all" in text
    conf = files("wfmon.conf")
    for group in ("controller", "filter", "penalty", "profile", "train"):
        options = sorted(f.name.removesuffix(".yaml") for f in conf.joinpath(group).iterdir()
                         if f.name.endswith(".yaml"))
        assert f"{group} {' | '.join(options)}" in text, group
    examples = text.split("Examples:")[1]
    assert examples.count(f"wfmon {command} ") == {"train": 3}.get(command, 2)  # every example given


def test_shell_completion_installs_and_completes_groups_options_and_keys(cli, monkeypatch):
    script = cli("evaluate", "--shell-completion", "install=bash")
    assert script.returncode == 0 and "_WFMON_COMPLETE=complete_bash" in script.stdout
    assert "COMP_WORDBREAKS=${COMP_WORDBREAKS//=}" in script.stdout  # controller=re reaches us as one word
    top = " ".join(cli("--help").stdout.split())
    assert "--install-completion" in top and "wfmon evaluate --cfg job" in top
    monkeypatch.setenv("_WFMON_COMPLETE", "complete_bash")
    monkeypatch.setenv("COMP_WORDS", "wfmon evaluate seeds=3 controller=rec")
    monkeypatch.setenv("COMP_CWORD", "3")
    assert cli().stdout.split() == ["controller=receding_horizon", "controller=receding_horizon_reward"]
    monkeypatch.setenv("COMP_WORDS", "wfmon train fire.wind")
    monkeypatch.setenv("COMP_CWORD", "2")
    assert cli().stdout.split() == ["fire.wind_field=", "fire.wind_max="]  # every key that starts so
    monkeypatch.setenv("COMP_WORDS", "wfmon ev")
    monkeypatch.setenv("COMP_CWORD", "1")
    assert cli().stdout.split() == ["evaluate"]


def test_cfg_shows_a_dqn_job_whose_policy_is_not_trained_yet(cli, tmp_path):
    run = cli("evaluate", "--cfg", "job", "controller=dqn", f"controller.policy={tmp_path / 'none.pt'}")
    assert run.returncode == 0, run.stderr
    assert yaml.safe_load(run.stdout)["controller"]["policy"] == str(tmp_path / "none.pt")


@pytest.mark.parametrize("override", ["dqn.conv_filters=8", "train=wfmon", "+train.lr=0.1", "train.n_step=3"])
def test_an_evaluation_refuses_a_key_that_only_shapes_a_training(cli, override):
    """A dqn job flies its policy file's own network: a dqn.* or train.* override would change nothing."""
    run = cli("evaluate", "seeds=1", override)
    assert run.returncode == 2 and override.lstrip("+").split("=")[0] in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1
