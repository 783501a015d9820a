"""Runs a user can find again: an evaluation's default folder and its closing line; a policy kept from overwrites."""

import pytest
from test_logs import EVAL
from tiny import TINY, dirs

from wfmon.control.dqn import load_policy


@pytest.mark.slow  # over 1.5 s: the quick subset stays under 2 minutes
def test_the_same_evaluation_twice_lands_in_one_folder_and_says_what_it_added(cli, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    first = cli(*EVAL, "-q")
    assert first.returncode == 0, first.stderr
    folder = "outputs/evaluate/controller=random,filter.passive_pf=false,time_limit_s=10"
    assert first.stdout.strip() == f"results: {folder}: 1 new, 0 already there"  # -q: still the one line
    again = cli(EVAL[0], "time_limit_s=10", "filter.passive_pf=false", "seeds=2", "controller=random")
    assert again.returncode == 0, again.stderr
    assert again.stdout.strip().splitlines()[-1] == f"results: {folder}: 1 new, 1 already there"
    assert [p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("episodes.csv")] == [f"{folder}/episodes.csv"]
    written = {p: p.stat().st_mtime_ns for p in (tmp_path / folder).rglob("*") if p.is_file()}
    done = cli(EVAL[0], "time_limit_s=10", "filter.passive_pf=false", "seeds=2", "controller=random")
    assert done.stdout.strip().splitlines()[-1] == f"results: {folder}: 0 new, 2 already there"
    assert {p: p.stat().st_mtime_ns for p in (tmp_path / folder).rglob("*") if p.is_file()} == written  # no launch


def test_a_default_folder_name_never_carries_a_path(cli, tmp_path, monkeypatch):
    from wfmon.jobs.identity import default_dir

    assert default_dir([]) == "outputs/evaluate/default"
    assert default_dir(["seeds=5", "evaluate.n_jobs=1", "b=2", "a=1"]) == "outputs/evaluate/a=1,b=2"
    odd = default_dir(["controller=dqn", "controller.policy=../x/p.pt"])
    assert odd.count("/") == 2 and odd != default_dir(["controller=dqn", "controller.policy=.._x_p.pt"])


@pytest.mark.slow  # over 1.5 s: the quick subset stays under 2 minutes
def test_train_refuses_to_overwrite_a_policy_unless_told(cli, tmp_path):
    assert cli("train", "-q", "train.samples=100", *TINY, *dirs(tmp_path)).returncode == 0
    policy = tmp_path / "policies" / "tiny.pt"
    before = policy.read_bytes()
    again = cli("train", "-q", "train.samples=200", *TINY, *dirs(tmp_path))
    assert again.returncode == 2 and len(again.stderr.splitlines()) == 1
    assert str(policy) in again.stderr and "train.overwrite=true" in again.stderr
    assert policy.read_bytes() == before
    told = cli("train", "-q", "train.samples=200", "train.overwrite=true", *TINY, *dirs(tmp_path))
    assert told.returncode == 0, told.stderr
    assert load_policy(policy)[2]["samples"] >= 200
