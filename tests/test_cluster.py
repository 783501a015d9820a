"""``wfmon train --multirun`` on Hydra's launchers: one training per job, each named apart and resumable from its
checkpoint (what a SLURM requeue reruns); submitit_local stands in for SLURM."""

import pytest
import torch
from cli_run import wfmon
from tiny import TINY, dirs


def policy_meta(path):
    blob = torch.load(path, weights_only=True)
    return blob["meta"], blob["state_dict"]


@pytest.mark.slow
def test_train_multirun_through_submitit_local_trains_each_seed_and_filter_and_resumes(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher")
    where = dirs(tmp_path)[1:]  # no train.name: each job names itself dqn_<filter>_off_s<seed>
    args = ["train", "-q", "-m", "train.seed=0,1", "filter=ekf,pf", "hydra/launcher=submitit_local", *TINY, *where]
    run = wfmon(*args, "train.samples=150", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    names = [f"dqn_{f}_off_s{s}" for f in ("ekf", "pf") for s in (0, 1)]
    metas = {n: policy_meta(tmp_path / "policies" / f"{n}.pt") for n in names}
    assert all(150 <= meta["samples"] < 250 for meta, _ in metas.values())  # whole steps of the 2 envs
    first, second = metas["dqn_ekf_off_s0"][1], metas["dqn_ekf_off_s1"][1]
    assert any(not torch.equal(first[k], second[k]) for k in first)  # two seeds, two networks
    assert any((tmp_path / "runs" / "multirun").rglob("*.pkl"))  # submitit's own job files
    # A requeued job is the same job run again: it resumes from its checkpoint, here to a longer budget.
    again = wfmon(*args, "train.samples=250", "train.overwrite=true", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert all(policy_meta(tmp_path / "policies" / f"{n}.pt")[0]["samples"] >= 250 for n in names)
    logs = "".join(p.read_text() for p in (tmp_path / "runs" / "multirun").rglob("*.log"))
    resumed = [f"resumed {n} from {tmp_path / 'runs' / n / 'checkpoint.pt'} at {metas[n][0]['samples']} samples"
               for n in names]
    assert all(line in logs for line in resumed), logs[-2000:]
    # After a launch, the same command skips what is trained and trains the rest.
    (tmp_path / "policies" / "dqn_pf_off_s1.pt").unlink()
    rest = wfmon(*args, "train.samples=250", cwd=tmp_path)
    assert rest.returncode == 0, rest.stderr
    assert rest.stdout.count("already trained, skipped") == 3 and (tmp_path / "policies" / "dqn_pf_off_s1.pt").is_file()


def test_train_multirun_refuses_jobs_that_would_train_one_run(cli, tmp_path):
    run = cli("train", "-m", "train.lr=0.001,0.002", *TINY, *dirs(tmp_path)[1:])
    assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1
    assert "two jobs would train dqn_ekf_off" in run.stderr and "sweep train.seed" in run.stderr
    assert not (tmp_path / "runs").exists()


def test_train_multirun_shows_each_jobs_config_without_training(cli, tmp_path):
    run = cli("train", "-m", "--cfg", "job", "-p", "train.seed", "train.seed=0,1", *dirs(tmp_path)[1:])
    assert run.returncode == 0, run.stderr
    assert "# job 1 of 2: dqn_ekf_off_s0" in run.stdout and "# job 2 of 2: dqn_ekf_off_s1" in run.stdout
    assert not (tmp_path / "runs").exists()
