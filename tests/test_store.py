"""The results store: append-only, locked, claimed, resumable after SIGKILL, tidy; what export and plot read."""

import multiprocessing
import os
import random
import signal
import subprocess
import time
from pathlib import Path

import pandas as pd
import pytest
from cli_run import start

from wfmon.errors import HarnessError
from wfmon.store import episodes as store_module
from wfmon.store.episodes import COLUMNS, EpisodeStore, read_episodes

FAST = ["time_limit_s=10", "filter.passive_pf=false", "evaluate.quiet=true"]


def row(seed: int, digest: str = "h1", **kw) -> dict:
    out = {c: 1.0 for c in COLUMNS}
    out.update(controller="random", filter="ekf", penalty="off", over_fire=0.0, error_rate=0.1, profile="default",
               seed=seed, config_hash=digest, policy="")
    out.update(kw)
    return out


def flown_now(output: str) -> int:
    """The episodes a process says it flew itself."""
    return sum(int(line.split("(")[1].split(" flown now")[0]) for line in output.splitlines() if " flown now" in line)


# -- the store itself ---------------------------------------------------------------------------------------------
def test_appending_never_removes_another_hashs_rows(tmp_path):
    store = EpisodeStore(tmp_path)
    store.append([row(0, "old"), row(1, "old")])
    assert store.append([row(1, "new"), row(0, "new"), row(0, "old", fire_cells_observed=99.0)]) == 2
    rows = store.read()
    assert list(zip(rows.config_hash, rows.seed)) == [("old", 0), ("old", 1), ("new", 0), ("new", 1)]
    assert rows.fire_cells_observed.tolist() == [1.0] * 4  # the row already there is kept


def _append_many(folder: str, first: int) -> None:
    store = EpisodeStore(Path(folder))
    for seed in range(first, first + 15):
        store.append([row(seed)])


@pytest.mark.slow  # over 2 s: the quick subset stays under 2 minutes
def test_concurrent_appends_lose_no_row(tmp_path):
    ctx = multiprocessing.get_context("spawn")
    procs = [ctx.Process(target=_append_many, args=(str(tmp_path), first)) for first in (0, 100, 200)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
    assert [p.exitcode for p in procs] == [0, 0, 0]
    assert sorted(EpisodeStore(tmp_path).read().seed) == [*range(15), *range(100, 115), *range(200, 215)]


def test_a_store_reads_the_lines_another_process_appended_and_sets_aside_only_a_torn_tail(tmp_path, caplog):
    mine, theirs = EpisodeStore(tmp_path), EpisodeStore(tmp_path)
    mine.append([row(0)])
    store_module._INDEXES.clear()  # what another process's store knows: nothing yet
    assert theirs.seeds("h1") == {0} and theirs.append([row(1)]) == 1
    store_module._INDEXES.clear()
    assert mine.append([row(2), row(1)]) == 1 and mine.count() == 3
    assert not (tmp_path / "episodes.csv.torn").exists() and "cut off" not in caplog.text
    with open(mine.path, "a") as handle:
        handle.write("random,ekf,off")  # a crash in the middle of a row's line
    assert mine.append([row(3)]) == 1
    assert sorted(mine.read().seed) == [0, 1, 2, 3] and "cut off" in caplog.text
    assert (tmp_path / "episodes.csv.torn").read_text() == "random,ekf,off\n"


def _hold_claim(folder: str, ready, release) -> None:
    with EpisodeStore(Path(folder)).claim("h1", 3) as mine:
        assert mine
        ready.set()
        release.wait(30)


def test_an_episode_claimed_by_another_process_is_left_to_it(tmp_path):
    ctx = multiprocessing.get_context("spawn")
    ready, release = ctx.Event(), ctx.Event()
    holder = ctx.Process(target=_hold_claim, args=(str(tmp_path), ready, release))
    holder.start()
    assert ready.wait(60)
    store = EpisodeStore(tmp_path)
    with store.claim("h1", 3) as mine:
        assert not mine
    with store.claim("h1", 4) as mine:
        assert mine
    release.set()
    holder.join(30)
    with store.claim("h1", 3) as mine:  # the kernel released the holder's lock when it ended
        assert mine


@pytest.mark.parametrize("edit, message", [
    (lambda text: text[:-12], "line 3: the last row lacks its line end"),  # a last row cut off
    (lambda text: text[:-12] + "\n", "line 3: 22 fields where the header has 25"),  # a truncated row, ended
    # a field too many
    (lambda text: text.replace("\nrandom", "\nrandom,extra", 1), "line 2: 26 fields where the header has 25"),
    (lambda text: text.replace(",default,", ",,", 1), "line 2: empty field profile"),
])
def test_a_bad_row_is_named_by_file_and_line(tmp_path, edit, message):
    store = EpisodeStore(tmp_path)
    store.append([row(0), row(1)])
    store.path.write_text(edit(store.path.read_text()))
    with pytest.raises(HarnessError) as err:
        read_episodes(store.path)
    assert str(store.path) in str(err.value) and message in str(err.value)


def test_rows_from_before_config_records_are_superseded_by_their_sweep_folders_name(tmp_path):
    """Rows written before ``configs/`` existed lack a record and, for some, their swept column: the job folder's
    name (its overrides) says what they flew, so a newer hash of the same job supersedes them."""
    from wfmon.analysis.results import gather

    job = tmp_path / "controller=random,filter.passive_pf=True,penalty=off"
    job.mkdir()
    old = [row(s, "old", **{"filter.passive_pf": None}) for s in (0, 1)]
    new = [row(s, "new", **{"filter.passive_pf": True}) for s in (0, 1, 2)]
    pd.DataFrame([*old, *new]).to_csv(job / "episodes.csv", index=False)
    EpisodeStore(job).register("new", {"config": {"filter": {"passive_pf": True}}})
    episodes = gather(tmp_path)
    assert episodes.groupby("config_hash").superseded.all().to_dict() == {"new": False, "old": True}
    assert episodes["filter.passive_pf"].tolist() == [True] * 5


def test_a_job_folder_s_newer_policy_supersedes_the_one_its_overrides_resolved_to_before(tmp_path):
    """A profile that names its own policies: the same sweep job now flies another file. In its job folder the
    newer hash replaces the older; where the folder names the policy, or is not named by overrides, both stay."""
    from wfmon.analysis.results import gather

    for name, penalty in (("controller=dqn,filter=ekf,penalty=off,profile=reference", "off"),  # superseded
                          ("controller.policy=b.pt,controller=dqn,filter=ekf,penalty=low", "low"),  # both kept
                          ("mine", "high")):  # evaluate.dir given: both kept
        job = tmp_path / name
        job.mkdir()
        old = [row(s, f"{name}-old", controller="dqn", penalty=penalty, policy="results/policies/a.pt")
               for s in (0, 1)]
        new = [row(s, f"{name}-new", controller="dqn", penalty=penalty, policy="results/policies/b.pt")
               for s in (0, 1)]
        pd.DataFrame([*old, *new]).to_csv(job / "episodes.csv", index=False)
        EpisodeStore(job).register(f"{name}-old", {"created": "2026-12-01"})
        EpisodeStore(job).register(f"{name}-new", {"created": "2026-12-20"})
    superseded = gather(tmp_path).groupby("config_hash").superseded.all().to_dict()
    job = "controller=dqn,filter=ekf,penalty=off,profile=reference"
    assert len(superseded) == 6 and superseded.pop(f"{job}-old") and not superseded.pop(f"{job}-new")
    assert not any(superseded.values()), superseded


def test_a_key_only_the_folder_names_tells_its_jobs_apart(tmp_path):
    """Rows written before a config group at a package (``ekf@reward_ekf``) had a column of their own: the job
    folders' names, also a name that a value with a slash split into folders, keep the two configurations apart
    instead of one superseding the other."""
    from wfmon.analysis.results import gather

    names = ["controller=random,ekf@reward_ekf=default", "controller=random,ekf@reward_ekf=reference",
             "controller.policy=results/policies/p.pt,controller=dqn,ekf@reward_ekf=default",
             "controller.policy=results/policies/p.pt,controller=dqn,ekf@reward_ekf=reference"]
    for i, name in enumerate(names):
        job = tmp_path / name
        job.mkdir(parents=True)
        controller = name.split("controller=")[1].split(",")[0]
        pd.DataFrame([row(s, f"h{i}", controller=controller) for s in (0, 1)]).to_csv(job / "episodes.csv",
                                                                                  index=False)
    episodes = gather(tmp_path)
    assert not episodes.superseded.any()
    flown = episodes.groupby(["controller", "ekf@reward_ekf"]).config_hash.unique().map(list).to_dict()
    assert flown == {("dqn", "default"): ["h2"], ("dqn", "reference"): ["h3"],
                     ("random", "default"): ["h0"], ("random", "reference"): ["h1"]}


# -- through the CLI ----------------------------------------------------------------------------------------------
@pytest.mark.slow  # over 2 s: the quick subset stays under 2 minutes
def test_a_retrained_policy_keeps_the_old_rows_and_plots_only_the_new(cli, tmp_path):
    """Finding 2: re-evaluating after a retrain used to drop every earlier row of the folder."""
    from wfmon.control.dqn import QNetwork, save_policy
    from wfmon.control.features import DQNParams

    policy = tmp_path / "p.pt"
    args = ["evaluate", "controller=dqn", f"controller.policy={policy}", "seeds=1", f"evaluate.dir={tmp_path / 'r'}",
            *FAST]
    for weights in (0.0, 1.0):  # train, evaluate, "retrain", evaluate again
        net = QNetwork(DQNParams())
        for p in net.parameters():
            p.data.fill_(weights)
        save_policy(policy, net, DQNParams(), {})
        proc = cli(*args)
        assert proc.returncode == 0, proc.stderr
    rows = pd.read_csv(tmp_path / "r" / "episodes.csv")
    assert len(rows) == 2 and rows.config_hash.nunique() == 2
    assert len(list((tmp_path / "r" / "configs").glob("*.yaml"))) == 2
    export = cli("export", str(tmp_path / "r"), "-o", str(tmp_path / "all.csv"))
    assert export.returncode == 0, export.stderr
    assert "superseded" in export.stderr and rows.config_hash.iloc[1] in export.stderr
    summary = pd.read_csv(tmp_path / "all_summary.csv")
    assert len(summary) == 2 and summary.set_index("config_hash").superseded.to_dict() == {
        rows.config_hash.iloc[0]: True, rows.config_hash.iloc[1]: False}
    assert pd.read_csv(tmp_path / "all.csv").superseded.tolist() == [True, False]
    plot = cli("plot", str(tmp_path / "r"))
    assert plot.returncode == 0 and "superseded" in plot.stderr, plot.stderr
    assert "| DQN + EKF | off | 1 |" in (tmp_path / "r" / "figures" / "comparison.md").read_text()


@pytest.mark.slow
def test_two_writers_with_different_seeds_keep_every_row(tmp_path):
    """Finding 3: two evaluations of one config into one folder, seeds 0-5 and 6-11, used to lose 6 rows."""
    common = ["evaluate", "controller=random", "seeds=6", "evaluate.n_jobs=1", f"evaluate.dir={tmp_path}", *FAST]
    procs = [start(*common, "first_seed=0"), start(*common, "first_seed=6")]
    outputs = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], outputs
    rows = pd.read_csv(tmp_path / "episodes.csv")
    assert rows.seed.tolist() == list(range(12)) and rows.config_hash.nunique() == 1


@pytest.mark.slow
def test_two_identical_commands_fly_each_episode_once(tmp_path):
    common = ["evaluate", "controller=random", "seeds=8", "evaluate.n_jobs=2", f"evaluate.dir={tmp_path}", *FAST]
    procs = [start(*common), start(*common)]
    outputs = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], outputs
    assert sum(flown_now(out) for out, _ in outputs) == 8, outputs
    assert pd.read_csv(tmp_path / "episodes.csv").seed.tolist() == list(range(8))


@pytest.mark.slow
def test_sigkill_at_random_points_loses_and_duplicates_nothing(cli, tmp_path):
    """Kill a two-worker evaluation, then a pair of concurrent ones, at random moments; rerun: the same rows.

    The moment is drawn in rows written, not seconds, so that a fast machine cannot finish before the kill: wait
    for a random number of rows, then a random fraction of a second more (mid-episode, mid-write)."""
    seeds = 16
    # Whole 300 s episodes (not FAST's 10): with the harness's per-episode cost down from about 0.1 s to a few
    # ms, sixteen short episodes can end within the half second this test may wait after its rows
    args = ["evaluate", "controller=random", f"seeds={seeds}", "evaluate.n_jobs=2", *FAST[1:]]
    reference = cli(*args, f"evaluate.dir={tmp_path / 'ref'}")
    assert reference.returncode == 0, reference.stderr
    expected = pd.read_csv(tmp_path / "ref" / "episodes.csv").drop(columns="wall_time_s")
    rng = random.Random(13)
    for writers in (1, 2):
        folder = tmp_path / f"killed{writers}"
        procs = [start(*args, f"evaluate.dir={folder}") for _ in range(writers)]
        _wait_for_rows(folder / "episodes.csv", rng.randint(1, 8), procs)
        time.sleep(rng.uniform(0.0, 0.5))
        for p in procs:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
        partial = len(pd.read_csv(folder / "episodes.csv")) if (folder / "episodes.csv").exists() else 0
        assert partial < seeds, "killed too late to test anything"
        again = cli(*args, f"evaluate.dir={folder}")
        assert again.returncode == 0, again.stderr
        got = pd.read_csv(folder / "episodes.csv").drop(columns="wall_time_s")
        pd.testing.assert_frame_equal(got, expected)


@pytest.mark.slow
def test_workers_do_not_outlive_a_killed_parent(tmp_path):
    proc = start("evaluate", "controller=receding_horizon", "seeds=4", "evaluate.n_jobs=2", "time_limit_s=200",
                 "filter.passive_pf=false", "evaluate.quiet=true", f"evaluate.dir={tmp_path}")
    deadline = time.monotonic() + 120
    children: set[int] = set()
    while time.monotonic() < deadline and len(children) < 2:
        children = {int(p) for p in _children(proc.pid)}
        time.sleep(0.2)
    assert children, "the evaluation started no worker"
    time.sleep(2.0)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.monotonic() + 15
    while time.monotonic() < deadline and any(_alive(p) for p in children):
        time.sleep(0.2)
    assert not [p for p in children if _alive(p)]
    for p in children:  # tidy up if the test failed
        try:
            os.kill(p, signal.SIGKILL)
        except ProcessLookupError:
            pass


def _wait_for_rows(path: Path, rows: int, procs: list[subprocess.Popen], timeout_s: float = 120.0) -> None:
    """Return once ``path`` holds ``rows`` data rows (the store replaces it atomically, so it reads whole)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if path.exists() and len(path.read_text().splitlines()) - 1 >= rows:
            return
        assert all(p.poll() is None for p in procs), "an evaluation ended before it was killed"
        time.sleep(0.05)
    raise AssertionError(f"{path} did not reach {rows} rows in {timeout_s:.0f} s")


def _children(pid: int) -> list[str]:
    out = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout.split()
    return [c for c in out if "loky" in Path(f"/proc/{c}/cmdline").read_text(errors="replace")
            or "joblib" in Path(f"/proc/{c}/cmdline").read_text(errors="replace")]


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as handle:
            return handle.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.slow
def test_swept_keys_are_columns_and_split_the_figures(cli, tmp_path):
    """Finding 8: fire.wind_max=0.2,0.8 used to export two rows told apart only by config_hash, one plot line.

    A job that did not override the key (random here) takes the value it evaluated, from its configs/ record.
    """
    from wfmon.sim.fire import FireParams

    for args in (["-m", "controller=heuristic", "fire.wind_max=0.2,0.8"], ["controller=random"]):
        proc = cli("evaluate", *args, "seeds=2", f"evaluate.dir={tmp_path}", *FAST)
        assert proc.returncode == 0, proc.stderr
    for f in tmp_path.rglob("episodes.csv"):
        assert "fire.wind_max" in pd.read_csv(f).columns or f.parent == tmp_path
    export = cli("export", str(tmp_path), "-o", str(tmp_path / "all.csv"))
    assert export.returncode == 0, export.stderr
    summary = pd.read_csv(tmp_path / "all_summary.csv").set_index("controller")
    assert sorted(summary.loc["heuristic", "fire.wind_max"]) == [0.2, 0.8]
    assert summary.loc["random", "fire.wind_max"] == FireParams().wind_max
    plot = cli("plot", str(tmp_path))
    assert plot.returncode == 0, plot.stderr
    assert "cannot show fire.wind_max" in plot.stderr
    names = {p.name for p in (tmp_path / "figures").iterdir()}
    assert {"fig3_default_fire.wind_max=0.2.png", "fig3_default_fire.wind_max=0.8.png",
            f"fig3_default_fire.wind_max={FireParams().wind_max}.png"} <= names
    table = (tmp_path / "figures" / "comparison.md").read_text()
    assert table.count("| Heuristic | off | 2 |") == 2 and "fire.wind_max=0.2:" in table


@pytest.mark.slow
def test_a_missing_or_corrupt_map_file_skips_its_figure_with_a_warning(cli, tmp_path):
    proc = cli("evaluate", "-m", "controller=random,heuristic", "seeds=1", f"evaluate.dir={tmp_path}", *FAST)
    assert proc.returncode == 0, proc.stderr
    jobs = sorted(p.parent for p in tmp_path.rglob("maps_seed0.npz"))
    jobs[0].joinpath("maps_seed0.npz").write_bytes(b"PK\x03\x04 not a zip")
    jobs[1].joinpath("maps_seed0.npz").unlink()
    plot = cli("plot", str(tmp_path))
    assert plot.returncode == 0, plot.stderr
    warnings = [ln for ln in plot.stderr.splitlines() if ln.startswith("warning:")]
    assert len(warnings) == 2 and all("cannot read" in w and "maps_seed0.npz" in w for w in warnings), plot.stderr
    assert "no such file" in plot.stderr and (tmp_path / "figures" / "fig3.png").exists()
    assert not list((tmp_path / "figures").glob("trajectories_*"))
