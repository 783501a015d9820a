"""A researcher's first hour, through the CLI where they meet it: a smoke training that trains, the committed
policies found wherever the command runs, new files kept out of the committed ones, hints that fit."""

from pathlib import Path

import pytest
import torch
from cli_run import wfmon
from tiny import TINY, dirs

from wfmon.control.dqn import QNetwork, load_policy
from wfmon.paths import project_root

CHECKOUT = Path(__file__).resolve().parent.parent


@pytest.fixture
def elsewhere(tmp_path, monkeypatch):
    """A working folder outside the checkout, as a user's own project folder."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("WFMON_HOME", raising=False)
    return tmp_path


def test_a_budget_that_updates_nothing_is_refused_and_one_that_explores_to_its_end_is_warned_about(cli, elsewhere):
    none = cli("train", "-q", "train=smoke", "train.samples=600", "train.learning_starts=600")
    assert none.returncode == 2 and none.stderr.startswith("error: train.samples=600 allows no update")
    assert not (elsewhere / "outputs").exists()  # refused before anything is written
    short = cli("train", "-q", "train.samples=200", *TINY, "train.eps_decay_samples=1000", *dirs(elsewhere))
    assert short.returncode == 0, short.stderr
    assert short.stderr.startswith("warning: train.samples=200 ends before train.eps_decay_samples=1000: "
                                   "epsilon is still 0.82")


@pytest.mark.slow  # the smoke training itself: some 30 s on two idle cores
def test_the_smoke_training_updates_its_network_and_writes_outside_the_committed_policies(cli, elsewhere):
    committed = sorted((CHECKOUT / "results" / "policies").iterdir())
    run = cli("train", "-q", "filter=ekf", "penalty=off", "train=smoke")
    assert run.returncode == 0, run.stderr
    assert "warning" not in run.stderr  # its exploration ends at eps_end, its budget updates
    policy = elsewhere / "outputs" / "policies" / "dqn_ekf_off_smoke.pt"
    network, params, meta = load_policy(policy)
    assert meta["updates"] > 100
    torch.manual_seed(0)  # the trainer's seed (train.seed=0) before it builds the Q-network
    initial = QNetwork(params)
    assert any(not torch.equal(a, b) for a, b in zip(network.state_dict().values(),
                                                      initial.state_dict().values(), strict=True))
    assert sorted((CHECKOUT / "results" / "policies").iterdir()) == committed
    assert f"controller.policy={Path('outputs/policies/dqn_ekf_off_smoke.pt')}" in run.stdout


def test_controller_dqn_flies_the_committed_policy_from_outside_the_checkout(cli, elsewhere):
    assert project_root() == CHECKOUT
    run = cli("simulate", "-q", "controller=dqn", "time_limit_s=4", "render.gif=false", "out_dir=sim")
    assert run.returncode == 0, run.stderr
    assert (elsewhere / "sim" / "trace.csv").exists()


def test_a_missing_policy_names_where_it_looked_and_the_command_only_for_the_default(cli, elsewhere):
    named = cli("simulate", "controller=dqn", "controller.policy=/x/nope.pt")
    assert named.returncode == 2 and len(named.stderr.splitlines()) == 1
    assert "looked for /x/nope.pt" in named.stderr and "wfmon train" not in named.stderr
    default = cli("simulate", "controller=dqn", "penalty=max")
    assert default.returncode == 2 and len(default.stderr.splitlines()) == 1
    wanted = Path("results/policies/dqn_ekf_max.pt")
    assert f"{elsewhere / wanted} and {CHECKOUT / wanted}" in default.stderr
    assert "`wfmon train filter=ekf penalty=max train.policy_dir=results/policies`" in default.stderr


def test_wfmon_home_names_the_checkout_whose_policies_fly(cli, elsewhere, monkeypatch):
    monkeypatch.setenv("WFMON_HOME", str(elsewhere / "nowhere"))
    run = cli("simulate", "controller=dqn", "time_limit_s=4", "render.gif=false", "out_dir=sim")
    assert run.returncode == 2 and str(elsewhere / "nowhere" / "results/policies/dqn_ekf_off.pt") in run.stderr


@pytest.mark.parametrize("args, said", [
    (["controler=heuristic"], "did you mean 'controller'?"),
    (["fire.wind_mx=1"], "did you mean 'fire.wind_max'?"),
    (["controller=heuristc"], "did you mean 'heuristic'?"),
    (["seeds:2"], "'seeds:2' is not an override: write seeds=2"),
    (["seeds", "2"], "'seeds 2' is not an override: write seeds=2"),
])
def test_a_misspelt_key_or_option_or_a_colon_is_answered_with_what_was_meant(cli, elsewhere, args, said):
    run = cli("evaluate", *args)
    assert run.returncode == 2 and len(run.stderr.splitlines()) == 1 and said in run.stderr, run.stderr
    assert "base_controller" not in run.stderr and "Lexer" not in run.stderr
    swept = cli("evaluate", "--multirun", *args, "penalty=off,high")  # the same words inside a multirun
    assert swept.returncode == 2 and said in swept.stderr, swept.stderr


def test_help_names_the_everyday_keys_and_where_output_goes(cli):
    for command, keys in (("evaluate", ("seeds=N", "first_seed=N", "time_limit_s=S", "evaluate.dir=DIR")),
                          ("simulate", ("seed=N", "out_dir=DIR")),
                          ("train", ("train=smoke", "outputs/policies", "train.run_dir"))):
        text = " ".join(cli(command, "--help").stdout.split())
        assert all(key in text for key in keys), (command, text)
        assert "Output:" in text and "Everyday keys:" in text
    assert "hydra/launcher=submitit_slurm on a cluster" in " ".join(cli("train", "--help").stdout.split())


def test_a_memory_refusal_names_the_keys_that_drive_it_and_only_the_workers_that_run(cli, elsewhere, monkeypatch):
    monkeypatch.setenv("WFMON_MEMORY_LIMIT_BYTES", str(2 * 2**30))
    one = cli("simulate", "aircraft.count=100000", "render.gif=false")
    assert one.returncode == 2 and "aircraft.count=100000" in one.stderr and "time_limit_s=300.0" in one.stderr
    assert "worker" not in one.stderr and "render.gif" not in one.stderr  # simulate runs in one process
    many = cli("evaluate", "aircraft.count=100000", "render.gif=false", "evaluate.n_jobs=2")
    assert many.returncode == 2 and "aircraft.count=100000" in many.stderr
    assert "x 2 workers (evaluate.n_jobs)" in many.stderr


@pytest.mark.slow  # a process of its own: the user's terminal, the launcher's workers included
def test_a_multirun_prints_each_job_s_progress_once_and_no_launcher_internals(elsewhere):
    run = wfmon("evaluate", "-m", "controller=heuristic,random", "seeds=2", "time_limit_s=2", "evaluate.dir=out",
                cwd=elsewhere)
    assert run.returncode == 0, run.stderr
    for job in ("controller=heuristic", "controller=random"):
        assert run.stdout.count(f"{job},time_limit_s=2: 1 of 2 episodes\n") == 1, run.stdout
    assert "Joblib.Parallel(" not in run.stdout + run.stderr and "[HYDRA]" not in run.stdout
    assert "evaluate.flown_file" not in run.stdout and "#0 : controller=heuristic" in run.stdout


def test_an_unusable_policy_folder_fails_in_one_line_before_the_training(cli, elsewhere):
    (elsewhere / "a_file").write_text("")
    run = cli("train", "train=smoke", "train.policy_dir=a_file/policies")
    assert run.returncode == 2 and run.stderr.splitlines() == [
        f"error: cannot write {elsewhere / 'a_file' / 'policies'}: Not a directory"]
    assert sorted(p.name for p in elsewhere.iterdir()) == ["a_file"]  # nothing was written, nothing trained


def test_cfg_job_prints_a_plug_in_s_config_even_when_its_code_is_not_on_the_path(cli, elsewhere):
    conf = CHECKOUT / "examples" / "plugins" / "conf"
    run = cli("simulate", "--cfg", "job", f"hydra.searchpath=[file://{conf}]", "controller=frontier")
    assert run.returncode == 0 and "_target_: frontier_planner.FrontierPlanner" in run.stdout
    assert run.stderr.startswith("warning: controller._target_=frontier_planner.FrontierPlanner: cannot import it")
