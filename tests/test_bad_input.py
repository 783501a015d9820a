"""Bad input, across all six commands: one line, exit status 2, the key or file named, nothing on disk changed.

The table runs ``wfmon.cli.main.main`` in this process (as ``click.testing`` does), so it stays fast; a few cases
also run as real processes, for the exit status the shell sees, and the errors raised inside Hydra jobs
(the basic and the joblib launcher) are checked with the checks before the launch switched off.
"""

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import torch
from cli_run import start, wfmon

from wfmon.cli import main as cli
from wfmon.runtime import release_slot
from wfmon.store.episodes import COLUMNS

FAST = ["time_limit_s=5", "filter.passive_pf=false", "evaluate.quiet=true", "seeds=1"]


def good_row(**kw) -> dict:
    row = {c: 1.0 for c in COLUMNS}
    row.update(controller="random", filter="ekf", penalty="off", over_fire=0.0, error_rate=0.1, profile="default",
               seed=0, config_hash="abc", policy="")
    row.update(kw)
    return row


def write_episodes(folder: Path, rows: list[dict]) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_csv(folder / "episodes.csv", index=False)
    return folder / "episodes.csv"


def make_files(tmp: Path) -> dict[str, Path]:
    """Every bad file the table refers to, by name."""
    files = {}
    files["EMPTY_PT"] = tmp / "empty.pt"
    files["EMPTY_PT"].write_bytes(b"")
    files["GARBAGE_PT"] = tmp / "garbage.pt"
    files["GARBAGE_PT"].write_bytes(os.urandom(512))
    files["FOREIGN_PT"] = tmp / "foreign.pt"
    torch.save({"state_dict": {"w": torch.zeros(2)}}, files["FOREIGN_PT"])
    files["MALICIOUS_PT"] = tmp / "malicious.pt"
    torch.save({"format": "wfmon-dqn-policy/1", "payload": Exploit()}, files["MALICIOUS_PT"])
    files["BROKEN_PT"] = tmp / "broken.pt"
    torch.save({"format": "wfmon-dqn-policy/1", "dqn": {"conv_filters": -3}, "state_dict": {}}, files["BROKEN_PT"])
    files["A_FILE"] = tmp / "a_file"
    files["A_FILE"].write_text("not a folder")
    files["CORRUPT_DIR"] = tmp / "corrupt"
    write_episodes(files["CORRUPT_DIR"] / "job", [good_row()])
    with open(files["CORRUPT_DIR"] / "job" / "episodes.csv", "a") as handle:
        handle.write("random,ekf,off,0.0,0.1,defau")  # a truncated last row
    files["DAMAGED_DIR"] = tmp / "damaged"  # a row cut short in the middle: no crash leaves that, a hand does
    write_episodes(files["DAMAGED_DIR"], [good_row(), good_row(seed=1)])
    text = (files["DAMAGED_DIR"] / "episodes.csv").read_text().split("\n")
    (files["DAMAGED_DIR"] / "episodes.csv").write_text("\n".join([text[0], text[1][:30], *text[2:]]))
    files["TEXT_DIR"] = tmp / "text"
    write_episodes(files["TEXT_DIR"], [good_row(), good_row(seed=1, fire_cells_observed="lots")])
    files["NEGATIVE_DIR"] = tmp / "negative"
    write_episodes(files["NEGATIVE_DIR"], [good_row(fire_cells_flown_over=-4)])
    files["GOOD_DIR"] = tmp / "good"
    write_episodes(files["GOOD_DIR"], [good_row()])
    files["NOPROFILE_DIR"] = tmp / "noprofile"
    write_episodes(files["NOPROFILE_DIR"], [{k: v for k, v in good_row().items() if k != "profile"}])
    files["NAN_DIR"] = tmp / "nan"
    write_episodes(files["NAN_DIR"], [good_row(seed="")])
    files["DUPLICATE_DIR"] = tmp / "duplicate"
    write_episodes(files["DUPLICATE_DIR"], [good_row(), good_row()])
    files["BINARY_DIR"] = tmp / "binary"
    files["BINARY_DIR"].mkdir()
    (files["BINARY_DIR"] / "episodes.csv").write_bytes(b"\xff\xfe\x00garbage\x00\x81")
    files["HEADER_DIR"] = tmp / "header"
    files["HEADER_DIR"].mkdir()
    (files["HEADER_DIR"] / "episodes.csv").write_text("")
    files["EMPTY_DIR"] = tmp / "empty_dir"
    files["EMPTY_DIR"].mkdir()
    files["BAD_SWEEP"] = tmp / "bad_sweep.yaml"
    files["BAD_SWEEP"].write_text("sweeps: [controller: random\n")
    files["KEYLESS_SWEEP"] = tmp / "keyless_sweep.yaml"
    files["KEYLESS_SWEEP"].write_text("dir: x\nsweeps: []\n")
    files["TYPO_SWEEP"] = tmp / "typo_sweep.yaml"
    files["TYPO_SWEEP"].write_text(f"dir: {tmp / 'sweep_out'}\nsweeps:\n  - {{controller: random}}\n"
                                   f"  - {{controller: heuristic, fire.wind_maxx: 0.3}}\n")
    files["RUN_DIR"] = tmp / "runs"
    (files["RUN_DIR"] / "dqn_ekf_off").mkdir(parents=True)
    (files["RUN_DIR"] / "dqn_ekf_off" / "checkpoint.pt").write_bytes(b"")
    files["NOWHERE"] = tmp / "nowhere"
    return files


class Exploit:
    """Unpickling this runs code, which ``weights_only`` loading must refuse."""

    def __reduce__(self):
        return (os.system, ("echo pwned > /tmp/wfmon_pwned",))


CASES = [
    # simulate: config keys, values, policies
    ("simulate", ["fire.foo=1"], "fire.foo"),
    ("simulate", ["camera.error_rate=nan"], "camera.error_rate"),
    ("simulate", ["fire.wind_max=nan"], "fire.wind_max"),
    ("simulate", ["time_limit_s=inf"], "time_limit_s"),
    ("simulate", ["time_limit_s=-1"], "time_limit_s"),
    ("simulate", ["pf.particles=-40"], "pf.particles"),
    ("simulate", ["aircraft.count=0"], "aircraft.count"),
    ("simulate", ["filter=kalman"], "filter/kalman"),
    ("simulate", ["fire.size=5000", "filter=pf"], "fire.size"),
    ("simulate", ["time_limit_s=1e9"], "time_limit_s"),
    ("simulate", ["--bogus"], "--bogus"),
    ("simulate", ["controller=dqn", "controller.policy=EMPTY_PT"], "EMPTY_PT"),
    ("simulate", ["controller=dqn", "controller.policy=GARBAGE_PT"], "GARBAGE_PT"),
    ("simulate", ["out_dir=A_FILE/x", "time_limit_s=1"], "A_FILE"),
    # train
    ("train", ["train.name=../../x"], "train.name"),
    ("train", ["train.samples=-5"], "train.samples"),
    ("train", ["dqn.image_size=0"], "dqn.image_size"),
    ("train", ["train.samples=3000"], "train.learning_starts=35000"),  # a budget that would update nothing
    ("train", ["train.replay_size=8"], "train.replay_size=8"),
    ("train", ["train.run_dir=RUN_DIR", "train.samples=600000"], "checkpoint.pt"),
    ("train", ["train.device=tpu", "train.samples=600000"], "train.device='tpu'"),
    ("train", ["train.init_policy=GARBAGE_PT", "train.run_dir=NOWHERE", "train.samples=600000"], "GARBAGE_PT"),
    # evaluate: configs, policies, results folders, sweep files
    ("evaluate", ["controller=kalman"], "controller/kalman"),
    ("evaluate", ["controller=random,heuristic"], "--multirun"),
    ("evaluate", ["seeds=-1"], "seeds"),
    ("evaluate", ["evaluate.n_jobs=0"], "evaluate.n_jobs"),
    ("evaluate", ["penalty.over_fire=nan"], "penalty.over_fire"),
    ("evaluate", ["controller=heuristic", "controller.heuristic.gain=inf"], "controller.heuristic.gain=inf"),
    ("evaluate", ["controller=dqn", "controller.policy=NOWHERE.pt"], "NOWHERE.pt"),
    ("evaluate", ["controller=dqn", "controller.policy=EMPTY_PT"], "EMPTY_PT"),
    ("evaluate", ["controller=dqn", "controller.policy=GARBAGE_PT"], "GARBAGE_PT"),
    ("evaluate", ["controller=dqn", "controller.policy=FOREIGN_PT"], "FOREIGN_PT"),
    ("evaluate", ["controller=dqn", "controller.policy=MALICIOUS_PT"], "MALICIOUS_PT"),
    ("evaluate", ["controller=dqn", "controller.policy=BROKEN_PT"], "BROKEN_PT"),
    ("evaluate", ["evaluate.dir=DAMAGED_DIR"], "DAMAGED_DIR/episodes.csv, line 2"),  # a cut-off last row is mended
    ("evaluate", ["evaluate.dir=TEXT_DIR"], "TEXT_DIR/episodes.csv"),
    ("evaluate", ["evaluate.dir=A_FILE"], "A_FILE"),
    ("evaluate", ["evaluate.dir=A_FILE/sub"], "A_FILE"),
    ("evaluate", ["--sweep", "BAD_SWEEP"], "BAD_SWEEP"),
    ("evaluate", ["--sweep", "KEYLESS_SWEEP"], "KEYLESS_SWEEP"),
    ("evaluate", ["--sweep", "TYPO_SWEEP"], "TYPO_SWEEP"),
    ("evaluate", ["--sweep", "NOWHERE.yaml"], "NOWHERE.yaml"),
    # export
    ("export", ["NOWHERE", "-o", "OUT"], "NOWHERE"),
    ("export", ["CORRUPT_DIR", "-o", "OUT"], "CORRUPT_DIR/job/episodes.csv, line 3"),
    ("export", ["TEXT_DIR", "-o", "OUT"], "line 3: fire_cells_observed='lots'"),
    ("export", ["NEGATIVE_DIR", "-o", "OUT"], "fire_cells_flown_over=-4"),
    ("export", ["NOPROFILE_DIR", "-o", "OUT"], "profile"),
    ("export", ["NAN_DIR", "-o", "OUT"], "empty field seed"),
    ("export", ["DUPLICATE_DIR", "-o", "OUT"], "appears twice"),
    ("export", ["BINARY_DIR", "-o", "OUT"], "BINARY_DIR/episodes.csv"),
    ("export", ["HEADER_DIR", "-o", "OUT"], "HEADER_DIR/episodes.csv"),
    ("export", ["EMPTY_DIR", "-o", "OUT"], "EMPTY_DIR"),
    ("export", ["GOOD_DIR", "-o", "A_FILE/out.csv"], "A_FILE"),
    # plot
    ("plot", ["NOWHERE"], "NOWHERE"),
    ("plot", ["CORRUPT_DIR"], "CORRUPT_DIR/job/episodes.csv"),
    ("plot", ["NOPROFILE_DIR"], "profile"),
    ("plot", ["TEXT_DIR"], "fire_cells_observed"),
    ("plot", ["EMPTY_DIR"], "EMPTY_DIR"),
    ("plot", ["A_FILE"], "A_FILE"),
    # bench
    ("bench", ["--scale", "-1"], "--scale"),
    ("bench", ["--scale", "nan"], "--scale"),
    ("bench", ["--only", "nope"], "nope"),
    ("bench", ["--only", "fire_step", "-o", "A_FILE/b.csv"], "A_FILE"),
    ("bench", ["--only", "fire_step", "-o", "EMPTY_DIR"], "EMPTY_DIR"),
    ("bench", ["--compare", "NOWHERE"], "NOWHERE"),
    ("bench", ["--compare", "A_FILE"], "A_FILE"),
]


def snapshot(root: Path) -> dict[str, str]:
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
            for p in sorted(root.rglob("*"))}


def run_main(args: list[str], capsys) -> tuple[int, str]:
    saved = sys.argv
    sys.argv = ["wfmon", *args]
    try:
        with pytest.raises(SystemExit) as exit_:
            cli.main()
    finally:
        sys.argv = saved
        release_slot()  # as the command's process would at its end
    out = capsys.readouterr()
    return exit_.value.code, out.out + out.err


def resolve(args: list[str], files: dict[str, Path], tmp: Path) -> list[str]:
    names = sorted(files, key=len, reverse=True)
    out = []
    for a in args:
        for name in names:
            a = a.replace(name, str(files[name]))
        out.append(a.replace("OUT", str(tmp / "out.csv")))
    return out


@pytest.fixture(scope="module")
def bad_files(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("bad")
    return tmp, make_files(tmp)


def test_the_table_covers_every_command_and_forty_inputs():
    assert {c for c, _, _ in CASES} == {"simulate", "train", "evaluate", "export", "plot", "bench"}
    assert len({(c, tuple(a)) for c, a, _ in CASES}) == len(CASES) >= 40


@pytest.mark.parametrize("command, args, named", CASES, ids=[f"{c}:{' '.join(a)}" for c, a, _ in CASES])
def test_bad_input_is_one_line_exit_2_and_changes_nothing(command, args, named, bad_files, capsys, monkeypatch):
    tmp, files = bad_files
    monkeypatch.chdir(tmp)  # default output folders (outputs/...) would land here
    before = snapshot(tmp)
    args = resolve(args, files, tmp)
    if command in ("simulate", "train", "evaluate") and not any(a.startswith("--sweep") for a in args):
        args = [*args, "-q"]
    if command == "evaluate" and not any(a.startswith(("evaluate.dir", "--sweep")) for a in args):
        args.append(f"evaluate.dir={tmp / 'eval'}")
    code, output = run_main([command, *args], capsys)
    lines = output.strip().splitlines()
    assert code == 2, output
    assert "Traceback" not in output and len(lines) == 1 and lines[0].startswith("error: "), output
    assert resolve([named], files, tmp)[0] in lines[0]
    assert snapshot(tmp) == before
    assert not Path("/tmp/wfmon_pwned").exists()


@pytest.mark.slow  # real processes, each importing torch, numba and Hydra
@pytest.mark.parametrize("args, named", [
    (["simulate", "camera.error_rate=nan"], "camera.error_rate"),
    (["evaluate", "controller=dqn", "controller.policy=EMPTY_PT"], "EMPTY_PT"),
    (["export", "CORRUPT_DIR", "-o", "OUT"], "line 3"),
])
def test_a_real_process_exits_2_with_one_line(args, named, bad_files):
    tmp, files = bad_files
    before = snapshot(tmp)
    args = resolve(args, files, tmp)
    proc = wfmon(*args, timeout=120, cwd=tmp)
    assert proc.returncode == 2 and proc.stdout == "", proc.stdout + proc.stderr
    assert proc.stderr.startswith("error: ") and len(proc.stderr.splitlines()) == 1 and "Traceback" not in proc.stderr
    assert resolve([named], files, tmp)[0] in proc.stderr
    assert snapshot(tmp) == before


@pytest.mark.parametrize("launcher", [[], ["--multirun", "controller=random,heuristic"]],
                         ids=["basic launcher", "joblib launcher"])
def test_an_error_inside_a_hydra_job_is_one_line(launcher, tmp_path, capsys, monkeypatch):
    """With the checks before the launch off, the job itself meets the corrupt CSV and reports it in one line."""
    from wfmon.jobs import evaluate as harness

    monkeypatch.setattr(harness, "check_results_dir", lambda folder: None)
    if launcher:
        for controller in ("random", "heuristic"):
            job = tmp_path / f"controller={controller},filter.passive_pf=False,time_limit_s=5"
            write_episodes(job, [good_row()])
            (job / "episodes.csv").write_text("controller,seed\nrandom,zero\n")
    else:
        write_episodes(tmp_path, [good_row()])
        (tmp_path / "episodes.csv").write_text("controller,seed\nrandom,zero\n")
    code, output = run_main(["evaluate", *launcher, *FAST, f"evaluate.dir={tmp_path}"], capsys)
    assert code == 2 and "Traceback" not in output, output
    lines = [ln for ln in output.strip().splitlines() if ln.startswith("error:")]
    assert len(lines) == 1 and "episodes.csv lacks the columns" in lines[0], output


def _interrupt_an_evaluation(folder, signum=None) -> subprocess.Popen:
    """Start an evaluation, Ctrl-C it (or send ``signum``) once an episode is kept (so there is something to
    keep); the process."""
    import signal
    import time

    proc = start("evaluate", "controller=heuristic", "seeds=4000", "time_limit_s=15", "filter.passive_pf=false",
                 "evaluate.n_jobs=1", "evaluate.quiet=true", f"evaluate.dir={folder}", start_new_session=False,
                 env={**os.environ, "PYTHONFAULTHANDLER": "1"},  # a crash says where
                 # As a terminal's foreground job: a shell starts background jobs (and so a suite run in the
                 # background, and its children) with SIGINT ignored, and Python keeps it so.
                 preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    episodes = folder / "episodes.csv"
    while time.monotonic() < deadline and not (episodes.exists() and len(episodes.read_text().splitlines()) > 1):
        time.sleep(0.1)
    proc.send_signal(signum or signal.SIGINT)
    return proc


@pytest.mark.slow
@pytest.mark.parametrize("signame, code, word", [("SIGINT", 130, "interrupted"), ("SIGTERM", 143, "terminated")])
def test_ctrl_c_and_sigterm_say_what_was_kept_and_how_to_resume(tmp_path, signame, code, word):
    import signal

    signum = getattr(signal, signame)
    proc = _interrupt_an_evaluation(tmp_path / "first", signum)
    out, err = proc.communicate(timeout=120)
    if proc.returncode < 0 and proc.returncode != -signum:
        # Once in the full suite (never in 16 runs alone) the interrupted process died of SIGSEGV with nothing
        # on stderr: not understood yet. A second death fails the test, with faulthandler's trace in the message.
        proc = _interrupt_an_evaluation(tmp_path / "second", signum)
        out, err = proc.communicate(timeout=120)
    assert proc.returncode == code, out + err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert lines[-1].startswith(f"{word}: every finished episode is kept in ") and "rerun" in lines[-1], err
    assert "Traceback" not in err
