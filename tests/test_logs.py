"""Logging: each Hydra job's log file, -q and -v, no print in library code; the training's live curve and
TensorBoard scalars."""

import ast
import os
import signal
import subprocess
import time
from pathlib import Path

import pandas as pd
import pytest
from cli_run import start
from tiny import TINY, dirs

EVAL = ["evaluate", "controller=random", "seeds=1", "time_limit_s=10", "filter.passive_pf=false"]
@pytest.mark.slow  # over 2 s: the quick subset stays under 2 minutes
def test_an_evaluation_logs_into_its_job_folder_and_q_and_v_set_what_the_terminal_shows(cli, tmp_path):
    normal = cli(*EVAL, f"evaluate.dir={tmp_path / 'a'}")
    assert normal.returncode == 0, normal.stderr
    line = next(ln for ln in normal.stdout.splitlines() if "episodes of config" in ln)
    assert ": 1 episodes of config " in line and "(1 flown now" in line
    logged = (tmp_path / "a" / "evaluate.log").read_text()
    assert f"][wfmon.jobs.evaluate][INFO] - {line}" in logged
    assert "to fly" not in normal.stdout + logged  # the debug record, shown with -v only

    quiet = cli(*EVAL, "-q", f"evaluate.dir={tmp_path / 'b'}")
    assert quiet.returncode == 0 and "episodes of config" not in quiet.stdout
    assert "episodes of config" in (tmp_path / "b" / "evaluate.log").read_text()  # the file keeps it

    verbose = cli(*EVAL, "-v", f"evaluate.dir={tmp_path / 'c'}")
    assert verbose.returncode == 0 and ": config hash " in verbose.stdout and "to fly" in verbose.stdout
    assert "to fly" in (tmp_path / "c" / "evaluate.log").read_text()


def test_a_warning_is_one_stderr_line_and_no_info_goes_to_stderr(cli, tmp_path):
    run = cli(*EVAL, "controller=dqn", f"controller.policy={tmp_path / 'none.pt'}", "evaluate.skip_missing_policy=true",
              f"evaluate.dir={tmp_path}")
    assert run.returncode == 0, run.stderr
    assert [ln for ln in run.stderr.splitlines() if ln.startswith("warning: skipping ") and "no policy" in ln]
    assert "skipping" not in run.stdout


ALLOWED_PRINTS = {
    "app/hydra_cli.py": "--cfg prints the composed config, as Hydra does: the command's output",
    "bench/child.py": "a child process answers its parent in JSON on stdout",
    "bench/baseline_trainer.py": "a `python -m` script's own result lines",
}


def test_library_code_logs_instead_of_printing():
    root = Path(__file__).parents[1] / "wfmon"
    found = []
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        if rel in ALLOWED_PRINTS or rel.startswith("cli/"):  # the CLI writes its output with typer.echo
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "print":
                found.append(f"{rel}:{node.lineno}")
    assert not found


@pytest.mark.slow
def test_the_curve_file_grows_while_the_training_runs(tmp_path):
    curve = tmp_path / "runs" / "tiny" / "curve.csv"
    proc = start("train", "-q", "train.samples=1000000", "train.log_every=1", *TINY, *dirs(tmp_path),
                 stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline, rows = time.monotonic() + 180, 0
        while time.monotonic() < deadline and rows < 3 and proc.poll() is None:
            rows = len(pd.read_csv(curve)) if curve.exists() else 0
            time.sleep(0.2)
        assert proc.poll() is None, proc.stderr.read()
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    frame = pd.read_csv(curve)
    assert len(frame) >= 3 and frame.episode.tolist() == list(range(1, len(frame) + 1))
    assert not (tmp_path / "policies" / "tiny.pt").exists()  # the run had not ended: the curve came as it went


@pytest.mark.slow
def test_tensorboard_scalars_carry_sb3_s_names_and_the_curve_s_values(cli, tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    run = cli("train", "-q", "train.samples=400", "train.checkpoint_every=200", "train.validate_every=200",
              "train.validation_seeds=1", "train.tensorboard=true", *TINY, *dirs(tmp_path))
    assert run.returncode == 0, run.stderr
    events = EventAccumulator(str(tmp_path / "runs" / "tiny" / "tensorboard"))
    events.Reload()
    tags = set(events.Tags()["scalars"])
    assert {"rollout/ep_rew_mean", "rollout/exploration_rate", "train/loss", "time/fps", "time/time_elapsed",
            "eval/mean_reward", "charts/episodic_return"} <= tags
    curve = pd.read_csv(tmp_path / "runs" / "tiny" / "curve.csv")
    returns = events.Scalars("charts/episodic_return")
    assert [e.step for e in returns] == curve.samples.tolist()
    assert [e.value for e in returns] == pytest.approx(curve.return_mean.tolist(), rel=1e-6)
    assert [e.value for e in events.Scalars("rollout/exploration_rate")] == pytest.approx(curve.epsilon.tolist())
    table = pd.read_csv(tmp_path / "runs" / "tiny" / "validation_table.csv")
    evals = events.Scalars("eval/mean_reward")
    assert [e.step for e in evals] == table.samples.tolist()
    assert [e.value for e in evals] == pytest.approx(table.return_mean.tolist(), rel=1e-6)


@pytest.mark.slow
def test_jobs_side_by_side_report_progress_in_whole_lines(cli, tmp_path):
    """Under the joblib launcher two jobs' bars redrew over each other on one line: each job now writes lines."""
    from joblib.externals.loky import get_reusable_executor

    # Workers that an earlier test in this process started write to that test's captured stdout: start anew,
    # as a command's own process would.
    get_reusable_executor().shutdown(wait=True)
    run = cli("evaluate", "-m", "controller=random,heuristic", "seeds=4", "evaluate.n_jobs=2", "time_limit_s=10",
              "filter.passive_pf=false", f"evaluate.dir={tmp_path}")
    assert run.returncode == 0, run.stderr
    assert "\r" not in run.stderr and "episode/s" not in run.stderr
    for controller in ("random", "heuristic"):
        mine = [ln for ln in run.stdout.splitlines() if ln.startswith(f"controller={controller},")]
        assert mine[0].endswith(": 4 of 4 episodes to fly") and "4 episodes of config" in mine[-1]
        assert [ln.rsplit(": ", 1)[1] for ln in mine[1:-1]] == ["1 of 4 episodes", "2 of 4 episodes",
                                                               "3 of 4 episodes"]


@pytest.mark.slow
def test_ctrl_c_on_a_multirun_leaves_no_semaphore_behind(tmp_path):
    """A terminal's Ctrl-C reaches every process of the foreground group: the workers' progress bars held
    semaphores (tqdm's lock) that the resource tracker then reported as leaked."""
    proc = start("evaluate", "-m", "controller=random,heuristic", "seeds=400", "time_limit_s=60",
                 "filter.passive_pf=false", f"evaluate.dir={tmp_path}",
                 preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(tmp_path.rglob("episodes.csv"))) < 2:
        time.sleep(0.2)
    time.sleep(3.0)
    os.killpg(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "leaked semaphore" not in err and "Traceback" not in err, err
    assert err.strip().splitlines()[-1].startswith("interrupted: every finished episode is kept in")


@pytest.mark.slow
def test_quiet_quiets_hydra_s_own_lines_too(cli, tmp_path):
    run = cli("evaluate", "-q", "-m", "controller=random,heuristic", "seeds=1", "time_limit_s=10",
              "filter.passive_pf=false", f"evaluate.dir={tmp_path}")
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == f"results: {tmp_path}: 2 new, 0 already there"  # no [HYDRA] launch lines
