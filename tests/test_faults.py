"""Faults a cluster user meets, through the real command: a full disk mid-sweep, a row a crash cut off, a damaged
checkpoint or policy. Each ends in one ``error:`` line and exit status 2 (or a warned recovery), never a traceback
or a silent wrong number, and the same command afterwards completes with every seed exactly once."""

import contextlib
import os
import subprocess
import uuid
from pathlib import Path

import pandas as pd
import pytest
from tiny import TINY, dirs

from wfmon.control.dqn import damaged_member

FAST = ["controller=random", "time_limit_s=15", "filter.passive_pf=false", "evaluate.quiet=true"]


def error_lines(text: str) -> list[str]:
    """The lines of stderr that are not a progress bar's."""
    lines = [line for chunk in text.split("\n") for line in chunk.split("\r")]
    return [line for line in lines if line.strip() and "episode/s]" not in line and "|" not in line]


def values(folder: Path) -> pd.DataFrame:
    """A folder's rows without the wall time, in seed order: what an uninterrupted run must equal."""
    rows = pd.read_csv(folder / "episodes.csv").drop(columns="wall_time_s")
    return rows.sort_values("seed", ignore_index=True)


@contextlib.contextmanager
def small_disk(tmp_path: Path, size_kb: int):
    """A tmpfs of ``size_kb`` mounted under ``tmp_path`` (root only; skipped where the machine does not allow it)."""
    mount = tmp_path / f"disk-{uuid.uuid4().hex[:6]}"
    mount.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size_kb}k", "tmpfs", str(mount)],
                          capture_output=True, text=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a small file system here ({done.stderr.strip() or 'mount failed'})")
    try:
        yield mount
    finally:
        subprocess.run(["umount", "-l", str(mount)], capture_output=True)


def fill(mount: Path, leave_kb: int) -> Path:
    """Fill ``mount`` up to ``leave_kb`` free; returns the filler file (delete it to free the space)."""
    stat = os.statvfs(mount)
    free_kb = stat.f_bavail * stat.f_frsize // 1024
    filler = mount / "filler"
    with open(filler, "wb") as handle:
        handle.write(b"\0" * max(0, (free_kb - leave_kb) * 1024))
    return filler


@pytest.mark.slow
def test_a_disk_that_fills_mid_sweep_stops_in_one_line_and_the_rerun_stores_every_seed_once(cli, tmp_path):
    whole = tmp_path / "whole"
    assert cli("evaluate", "seeds=60", f"evaluate.dir={whole}", *FAST).returncode == 0
    with small_disk(tmp_path, 256) as disk:
        filler = fill(disk, 40)  # room for the job's small files and some 45 rows of 60 (measured)
        folder = disk / "D"
        failed = 0
        for n_jobs in ("1", "2"):
            run = cli("evaluate", "seeds=60", f"evaluate.n_jobs={n_jobs}", f"evaluate.dir={folder}", *FAST)
            if run.returncode == 0:  # the rows of the first attempt leave no room to fail in the second
                continue
            failed += 1
            lines = error_lines(run.stderr)
            assert run.returncode == 2 and len(lines) == 1 and "Traceback" not in run.stderr, run.stderr
            assert lines[0].startswith("error: cannot write") and "No space left on device" in lines[0]
            assert f"stored in {folder / 'episodes.csv'}, none lost" in lines[0]
            stored = pd.read_csv(folder / "episodes.csv")
            assert 0 < len(stored) < 60 and stored.seed.is_unique  # whole rows only: none cut off
            assert not (folder / "episodes.csv.torn").exists()
        assert failed  # the disk filled mid-sweep
        filler.unlink()
        rerun = cli("evaluate", "seeds=60", "evaluate.n_jobs=2", f"evaluate.dir={folder}", *FAST)
        assert rerun.returncode == 0, rerun.stderr
        pd.testing.assert_frame_equal(values(folder), values(whole))  # every seed once, the uninterrupted values


@pytest.mark.slow
def test_a_disk_full_before_the_first_episode_is_one_line_naming_the_folder(cli, tmp_path):
    with small_disk(tmp_path, 64) as disk:
        fill(disk, 0)
        run = cli("evaluate", "seeds=5", f"evaluate.dir={disk / 'D'}", *FAST)
    lines = error_lines(run.stderr)
    assert run.returncode == 2 and len(lines) == 1 and "Traceback" not in run.stderr, run.stderr
    assert lines[0].startswith(f"error: cannot write {disk / 'D'}") and "No space left on device" in lines[0]


def test_a_simulated_full_disk_while_a_row_is_written_leaves_the_rows_before_it_whole(tmp_path, monkeypatch):
    from test_store import row

    from wfmon.store import episodes as store_module
    from wfmon.store.episodes import EpisodeStore, read_episodes

    store = EpisodeStore(tmp_path)
    store.append([row(0), row(1)])
    real_write = os.write

    def half_then_full(fd, data):  # the kernel takes half the line, then the disk is full
        monkeypatch.setattr(store_module.os, "write", lambda *_: (_ for _ in ()).throw(OSError(28, "No space")))
        return real_write(fd, data[: len(data) // 2])

    monkeypatch.setattr(store_module.os, "write", half_then_full)
    with pytest.raises(OSError, match="No space"):
        store.append([row(2)])
    monkeypatch.setattr(store_module.os, "write", real_write)
    assert list(read_episodes(store.path).seed) == [0, 1]  # cut back to the last whole row
    assert store.append([row(2)]) == 1 and list(read_episodes(store.path).seed) == [0, 1, 2]


@pytest.mark.slow
def test_a_row_a_crash_cut_off_is_set_aside_by_the_rerun_which_flies_its_seed_again(cli, tmp_path):
    folder = tmp_path / "D"
    assert cli("evaluate", "seeds=3", f"evaluate.dir={folder}", *FAST).returncode == 0
    before = values(folder)
    data = (folder / "episodes.csv").read_bytes()
    (folder / "episodes.csv").write_bytes(data[: data.rstrip(b"\n").rfind(b"\n") + 1] + data.split(b"\n")[-2][:60])
    reader = cli("export", str(folder), "-o", str(tmp_path / "out.csv"))
    assert reader.returncode == 2 and "the last row lacks its line end" in reader.stderr  # a reader changes nothing
    assert not (folder / "episodes.csv.torn").exists()
    rerun = cli("evaluate", "seeds=3", f"evaluate.dir={folder}", *FAST)
    assert rerun.returncode == 0, rerun.stderr
    assert "was cut off" in rerun.stderr and "(seed 2)" in rerun.stderr
    assert (folder / "episodes.csv.torn").read_bytes() == data.split(b"\n")[-2][:60] + b"\n"
    pd.testing.assert_frame_equal(values(folder), before)  # seed 2 flown again, to the same values


def tiny_run(cli, tmp_path, samples: int, *extra: str):
    return cli("train", "-q", f"train.samples={samples}", "train.checkpoint_every=200", *TINY, *dirs(tmp_path),
               *extra)


def flip(path: Path, at: float = 0.5, count: int = 4) -> None:
    data = bytearray(path.read_bytes())
    start = int(len(data) * at)
    for k in range(start, start + count):
        data[k] ^= 0xFF
    path.write_bytes(bytes(data))


@pytest.mark.slow
def test_flipped_bytes_in_a_checkpoint_are_one_error_or_a_warned_fallback_never_a_silent_resume(cli, tmp_path):
    run_dir = tmp_path / "runs" / "tiny"
    assert tiny_run(cli, tmp_path, 400).returncode == 0
    (tmp_path / "policies" / "tiny.pt").unlink()  # train on, from the checkpoint at 400
    checkpoint = run_dir / "checkpoint.pt"
    good = checkpoint.read_bytes()
    flip(checkpoint)
    damaged = tiny_run(cli, tmp_path, 600)
    assert damaged.returncode == 2 and "Traceback" not in damaged.stderr, damaged.stderr
    assert error_lines(damaged.stderr) == [line for line in error_lines(damaged.stderr) if line.startswith("error:")]
    assert f"checkpoint {checkpoint} is damaged" in damaged.stderr and "CRC-32" in damaged.stderr
    assert "no earlier checkpoint reads whole" in damaged.stderr
    # a save cut short: the previous checkpoint kept beside a damaged new one; the resume falls back, warned
    (run_dir / "checkpoint.previous.pt").write_bytes(good)
    (run_dir / ".checkpoint.pt.x1y2.tmp").write_bytes(b"left by a killed write")
    resumed = tiny_run(cli, tmp_path, 600)
    assert resumed.returncode == 0, resumed.stderr
    assert "resuming from the previous checkpoint" in resumed.stderr and "is damaged" in resumed.stderr
    assert "removed 1 temporary file" in resumed.stderr and not list(run_dir.glob(".checkpoint*.tmp"))
    assert not (run_dir / "checkpoint.previous.pt").exists()  # removed once the next one read whole
    assert (run_dir / "checkpoint.damaged.pt").exists()  # kept aside: never rotated over the good one
    assert not damaged_member(run_dir / "checkpoint.pt")


@pytest.mark.slow
def test_a_run_that_lost_its_checkpoint_is_not_restarted_over_its_snapshots_silently(cli, tmp_path):
    run_dir = tmp_path / "runs" / "tiny"
    assert tiny_run(cli, tmp_path, 400).returncode == 0
    (tmp_path / "policies" / "tiny.pt").unlink()
    (run_dir / "checkpoint.pt").unlink()
    refused = tiny_run(cli, tmp_path, 400)
    assert refused.returncode == 2 and "holds an earlier run's snapshots" in refused.stderr, refused.stderr
    assert "train.overwrite=true" in refused.stderr
    fresh = tiny_run(cli, tmp_path, 400, "train.overwrite=true")
    assert fresh.returncode == 0, fresh.stderr
    aside = list(run_dir.glob("earlier-*"))
    assert len(aside) == 1 and (aside[0] / "curve.csv").exists() and list((aside[0] / "snapshots").glob("*.pt"))


def test_a_damaged_policy_is_one_error_not_other_numbers(cli, tmp_path):
    from wfmon.control.dqn import QNetwork, save_policy
    from wfmon.control.features import DQNParams

    params = DQNParams(image_size=16, conv_filters=4, conv_layers=2, image_dense=16, scalar_dense=8, head_dense=16)
    policy = save_policy(tmp_path / "p.pt", QNetwork(params), params, {})
    flip(policy, at=0.6)
    run = cli("simulate", "-q", "controller=dqn", f"controller.policy={policy}", "time_limit_s=5",
              "render.gif=false", f"out_dir={tmp_path / 'sim'}")
    assert run.returncode == 2 and f"policy {policy} is damaged" in run.stderr, run.stderr
    assert len(error_lines(run.stderr)) == 1


@pytest.mark.slow
def test_two_writers_on_the_same_seeds_each_count_their_own_episodes(tmp_path):
    import re

    from cli_run import start

    folder = tmp_path / "D"
    args = ("evaluate", "seeds=20", f"evaluate.dir={folder}", *FAST)
    procs = [start(*args) for _ in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), outs
    own = []
    for out, _ in outs:
        last = out.strip().splitlines()[-1]
        found = re.search(r": (\d+) new(?:, (\d+) by another process meanwhile)?, (\d+) already there", last)
        assert found, last
        own.append(int(found.group(1)))
        assert int(found.group(1)) + int(found.group(2) or 0) + int(found.group(3)) == 20
    assert sum(own) == 20 and len(pd.read_csv(folder / "episodes.csv")) == 20  # each seed flown by one of them


@pytest.mark.slow
def test_a_full_disk_while_a_checkpoint_is_saved_keeps_the_one_before_and_the_rerun_resumes(cli, tmp_path):
    with small_disk(tmp_path, 16384) as disk:
        base = disk / "t"
        first = tiny_run(cli, base, 400)
        assert first.returncode == 0, first.stderr
        (base / "policies" / "tiny.pt").unlink()
        run_dir = base / "runs" / "tiny"
        size_kb = (run_dir / "checkpoint.pt").stat().st_size // 1024
        filler = fill(disk, size_kb // 2)  # room for half a checkpoint
        full = tiny_run(cli, base, 800)
        lines = error_lines(full.stderr)
        assert full.returncode == 2 and len(lines) == 1 and "Traceback" not in full.stderr, full.stderr
        assert "No space left on device" in lines[0] and "checkpoint" in lines[0] and "is kept" in lines[0]
        assert not list(run_dir.glob(".checkpoint*.tmp"))  # nothing half-written left
        kept = [p for p in (run_dir / "checkpoint.pt", run_dir / "checkpoint.previous.pt") if p.exists()]
        assert kept and not damaged_member(kept[-1])  # the checkpoint kept reads whole
        filler.unlink()
        again = tiny_run(cli, base, 800)
        assert again.returncode == 0, again.stderr


@pytest.mark.slow
def test_a_full_disk_under_export_and_plot_is_one_line_and_leaves_no_partial_file(cli, tmp_path):
    folder = tmp_path / "D"
    assert cli("evaluate", "seeds=4", f"evaluate.dir={folder}", *FAST).returncode == 0
    with small_disk(tmp_path, 128) as disk:
        fill(disk, 0)
        export = cli("export", str(folder), "-o", str(disk / "all.csv"))
        assert export.returncode == 2 and "No space left on device" in export.stderr, export.stderr
        assert len(error_lines(export.stderr)) == 1 and not list(disk.glob("*all*"))
    import shutil

    with small_disk(tmp_path, 160) as disk:
        copy = disk / "D"
        shutil.copytree(folder, copy)
        fill(disk, 0)
        plot = cli("plot", "-q", str(copy))
        assert plot.returncode == 2 and "No space left on device" in plot.stderr, plot.stderr
        assert len(error_lines(plot.stderr)) == 1 and not list((copy / "figures").glob(".*.tmp"))


def _no_space(*_, **__):
    raise OSError(28, "No space left on device")


@pytest.mark.parametrize("where", ["hydra_config", "job_log", "reordering"])
def test_a_simulated_full_disk_at_each_write_point_is_one_error_line(cli, tmp_path, monkeypatch, where):
    import logging

    from hydra.core import utils as hydra_utils

    from wfmon.store.episodes import EpisodeStore

    if where == "hydra_config":  # Hydra writes the job's .hydra/*.yaml before the job runs
        monkeypatch.setattr(hydra_utils, "_save_config", _no_space)
    elif where == "job_log":  # the job's evaluate.log fills at a record
        monkeypatch.setattr(logging.FileHandler, "_open", lambda self: open(os.devnull, "w"))
        monkeypatch.setattr(logging.StreamHandler, "flush", lambda self: _no_space()
                            if getattr(self, "baseFilename", "").endswith(".log") else None)
    else:  # the job's last pass, which puts its rows in order
        monkeypatch.setattr(EpisodeStore, "settle", lambda self: _no_space())
    folder = tmp_path / "D"
    run = cli("evaluate", "seeds=3", f"evaluate.dir={folder}", *FAST[:-1])
    lines = error_lines(run.stderr)
    assert run.returncode == 2 and "Traceback" not in run.stderr and "Logging error" not in run.stderr, run.stderr
    assert len(lines) == 1 and lines[0].startswith("error: cannot write") and "No space left" in lines[0], lines
    if where != "hydra_config":  # every row was stored before the failing write, and the line says so
        assert "3 episodes stored" in lines[0] and len(pd.read_csv(folder / "episodes.csv")) == 3


def test_a_second_process_on_one_run_is_refused_and_the_lock_leaves_no_file(cli, tmp_path):
    from wfmon.app.train import hold_run

    run_dir = tmp_path / "runs" / "tiny"
    with hold_run(run_dir):
        run = tiny_run(cli, tmp_path, 200)
    assert run.returncode == 2 and "another process is training the run in" in run.stderr, run.stderr
    assert not (run_dir / ".run.lock").exists()


def test_a_full_disk_while_setting_a_cut_off_line_aside_leaves_no_empty_torn_file(tmp_path, monkeypatch):
    from test_store import row

    from wfmon.errors import HarnessError
    from wfmon.store import episodes as store_module
    from wfmon.store.episodes import EpisodeStore

    store = EpisodeStore(tmp_path)
    store.append([row(0), row(1)])
    cut = store.path.read_bytes()[:-20]
    store.path.write_bytes(cut)
    monkeypatch.setattr(store_module.os, "write", _no_space)
    with pytest.raises(HarnessError, match="cannot set the cut-off last line of .* aside into .*: No space"):
        store.repair()
    assert not (tmp_path / "episodes.csv.torn").exists() and store.path.read_bytes() == cut


def test_a_bad_hydra_override_inside_the_launch_is_one_line(cli, tmp_path):
    run = cli("evaluate", "--multirun", "controller=random,heuristic", "seeds=1", "hydra.launcher.n_jobs=two",
              f"evaluate.dir={tmp_path}", *FAST)
    assert run.returncode == 2 and "Traceback" not in run.stderr, run.stderr
    assert len(error_lines(run.stderr)) == 1 and "n_jobs" in run.stderr
