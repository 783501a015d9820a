"""The harness: evaluate and multirun through the real CLI, resuming a killed sweep, export, plot, bad input."""

import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from cli_run import start, wfmon

from wfmon.analysis.results import summarise
from wfmon.store.episodes import COLUMNS, order_columns

FAST = ["time_limit_s=15", "filter.passive_pf=false", "evaluate.quiet=true"]


@pytest.mark.slow
def test_multirun_writes_one_row_per_seed_per_job(cli, tmp_path):
    proc = cli("evaluate", "--multirun", "controller=random,heuristic", "penalty=off,high", "seeds=3",
                 f"evaluate.dir={tmp_path}", *FAST)
    assert proc.returncode == 0, proc.stderr
    files = sorted(tmp_path.rglob("episodes.csv"))
    assert len(files) == 4
    for f in files:
        rows = pd.read_csv(f)
        assert list(rows.columns) == order_columns([*COLUMNS, "filter.passive_pf", "time_limit_s"])  # FAST's keys
        assert rows.seed.tolist() == [0, 1, 2] and rows.config_hash.nunique() == 1
    both = pd.concat(pd.read_csv(f) for f in files)
    # The same seeds meet the same fires whatever the controller.
    assert both.groupby("seed").wind_x.nunique().max() == 1
    assert set(both.controller) == {"random", "heuristic"} and set(both.penalty) == {"off", "high"}


@pytest.mark.slow
def test_rows_do_not_depend_on_the_number_of_workers(cli, tmp_path):
    frames = []
    for n in (1, 2):
        proc = cli("evaluate", "controller=heuristic", "seeds=4", f"evaluate.n_jobs={n}",
                     f"evaluate.dir={tmp_path / str(n)}", *FAST)
        assert proc.returncode == 0, proc.stderr
        frames.append(pd.read_csv(tmp_path / str(n) / "episodes.csv").drop(columns="wall_time_s"))
    pd.testing.assert_frame_equal(frames[0], frames[1])


@pytest.mark.slow
def test_a_killed_sweep_resumes_without_duplicates_or_gaps(cli, tmp_path):
    args = ("evaluate", "--multirun", "controller=random,heuristic", "seeds=40", "evaluate.n_jobs=2",
            f"evaluate.dir={tmp_path}", *FAST)
    proc = start(*args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            rows = sum(len(pd.read_csv(f)) for f in tmp_path.rglob("episodes.csv"))
            if rows >= 2:
                break
            time.sleep(0.02)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    partial = sum(len(pd.read_csv(f)) for f in tmp_path.rglob("episodes.csv"))
    assert 2 <= partial < 80
    again = cli(*args)
    assert again.returncode == 0, again.stderr
    for f in tmp_path.rglob("episodes.csv"):
        assert pd.read_csv(f).seed.tolist() == list(range(40))


def test_export_summary_matches_a_hand_computation(cli, tmp_path):
    rows = []
    for controller, values in [("random", [10.0, 20.0, 60.0]), ("heuristic", [5.0, 7.0])]:
        for seed, v in enumerate(values):
            row = {c: 0.0 for c in COLUMNS}
            row.update(controller=controller, filter="ekf", penalty="off", over_fire=0.0, error_rate=0.1,
                       profile="default", seed=seed, fire_cells_observed=v, config_hash=controller, policy="")
            rows.append(row)
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    pd.DataFrame(rows[:3]).to_csv(tmp_path / "a" / "episodes.csv", index=False)
    pd.DataFrame(rows[3:]).to_csv(tmp_path / "b" / "episodes.csv", index=False)
    proc = cli("export", str(tmp_path), "-o", str(tmp_path / "all.csv"))
    assert proc.returncode == 0, proc.stderr
    assert len(pd.read_csv(tmp_path / "all.csv")) == 5
    summary = pd.read_csv(tmp_path / "all_summary.csv").set_index("controller")
    r = summary.loc["random"]
    assert r.n == 3 and r.mean_fire_cells_observed == pytest.approx(30.0)
    assert r.std_fire_cells_observed == pytest.approx(np.sqrt(((10 - 30) ** 2 + (20 - 30) ** 2 + (60 - 30) ** 2) / 2))
    assert r.ci95_fire_cells_observed == pytest.approx(4.302653 * r.std_fire_cells_observed / np.sqrt(3), rel=1e-5)
    h = summary.loc["heuristic"]
    assert h.ci95_fire_cells_observed == pytest.approx(12.706205 * np.sqrt(2) / np.sqrt(2), rel=1e-5)
    # every statistic reads `<statistic>_<metric>`, the metric as the export names it: no `_mean_mean`
    statistics = [c for c in summary.columns if c.startswith(("mean_", "std_", "ci95_"))]
    assert {c.partition("_")[2] for c in statistics} <= set(pd.read_csv(tmp_path / "all.csv").columns)
    assert "mean_belief_map_error_mean" in statistics and not any("_mean_" in c for c in summary.columns)
    assert not (tmp_path / "all_summary_long.csv").exists()

    proc = cli("export", str(tmp_path), "-o", str(tmp_path / "all.csv"), "--long")
    assert proc.returncode == 0 and "all_summary_long.csv" in proc.stdout
    long = pd.read_csv(tmp_path / "all_summary_long.csv")
    assert {"metric", "mean", "std", "ci_low", "ci_high", "n"} <= set(long.columns)
    assert len(long) == 2 * long.metric.nunique() and "fire_cells_observed" in set(long.metric)
    assert not any(c.startswith(("mean_", "ci95_")) for c in long.columns)
    row = long[(long.controller == "heuristic") & (long.metric == "fire_cells_observed")].iloc[0]
    assert (row["mean"], row.n) == (6.0, 2)  # (5 + 7) / 2, std sqrt(2), t(0.975, 1) = 12.706205
    assert (row.ci_low, row.ci_high) == pytest.approx((6 - 12.706205, 6 + 12.706205), rel=1e-6)


@pytest.mark.slow
def test_plot_writes_nonempty_figures(cli, tmp_path):
    proc = cli("evaluate", "--multirun", "controller=random,heuristic", "penalty=off,high", "seeds=2",
                 f"evaluate.dir={tmp_path}", *FAST)
    assert proc.returncode == 0, proc.stderr
    plot = cli("plot", str(tmp_path))
    assert plot.returncode == 0, plot.stderr
    figures = tmp_path / "figures"
    assert f"plot {tmp_path}: 100%" in plot.stderr  # its progress bar, to the end
    names = {p.name for p in figures.iterdir()}
    assert {ln.split(": ", 1)[1] for ln in plot.stdout.splitlines()} == {str(p) for p in figures.iterdir()}
    quiet = cli("plot", "-q", str(tmp_path))
    assert quiet.stdout.strip() == f"{len(names)} files: {figures}" and "plot" not in quiet.stderr
    assert {"fig3.png", "fig3.pdf", "trajectories_off.png", "trajectories_high.pdf", "comparison.md"} <= names
    assert all(p.stat().st_size > 5000 for p in figures.iterdir() if p.suffix in (".png", ".pdf"))
    table = (figures / "comparison.md").read_text()
    assert table.startswith("| method |") and "| Random | off | 2 |" in table and "| Heuristic | high | 2 |" in table
    claims = (figures / "claims.md").read_text()
    assert claims.startswith("Profile `default`, 2 seeds:") and claims.count("not yet tested") == 6


def test_summarise_groups_by_configuration():
    frame = pd.DataFrame({c: [0.0, 0.0] for c in COLUMNS})
    frame["controller"] = ["random", "random"]
    frame["config_hash"] = ["x", "y"]
    frame["policy"] = ["a.pt", "b.pt"]
    frame["fire_cells_observed"] = [1.0, 3.0]
    summary = summarise(frame)
    assert list(summary.policy) == ["a.pt", "b.pt"] and list(summary.mean_fire_cells_observed) == [1.0, 3.0]


# Bad input of every command, sweep files and results folders included: tests/test_bad_input.py.


@pytest.mark.slow
def test_a_two_job_sweep_through_the_submitit_local_launcher(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher")
    proc = wfmon("evaluate", "--multirun", "controller=random,heuristic", "seeds=2", "hydra/launcher=submitit_local",
                 f"evaluate.dir={tmp_path}", *FAST)
    assert proc.returncode == 0, proc.stderr
    files = sorted(tmp_path.rglob("episodes.csv"))
    assert len(files) == 2 and all(pd.read_csv(f).seed.tolist() == [0, 1] for f in files)
    assert any(tmp_path.rglob("*submitit*")) or any(tmp_path.rglob("*.pkl"))


@pytest.mark.slow
def test_plot_draws_fig6_when_the_observation_error_varies(cli, tmp_path):
    rng = np.random.default_rng(0)
    for filt in ("ekf", "pf"):
        for rate in (0.10, 0.35):
            for penalty, lam in (("off", 0.0), ("high", 5.0)):
                job = tmp_path / f"{filt}_{rate}_{penalty}"
                job.mkdir()
                rows = []
                for seed in range(3):
                    row = {c: float(rng.integers(0, 100)) for c in COLUMNS}
                    row.update(controller="dqn", filter=filt, penalty=penalty, over_fire=lam, error_rate=rate,
                               profile="default", seed=seed, config_hash=f"{filt}{rate}{penalty}", policy="p.pt")
                    rows.append(row)
                pd.DataFrame(rows).to_csv(job / "episodes.csv", index=False)
                pd.DataFrame({"aircraft": [0, 0, 1, 1], "x_m": [100.0, 200, 800, 700], "y_m": [100.0, 300, 800, 600]}
                             ).to_csv(job / "trace_seed0.csv", index=False)
                fire = np.zeros((100, 100), bool)
                fire[40:60, 40:60] = True
                np.savez(job / "maps_seed0.npz", burning=fire, ever_burned=fire, belief=rng.random((100, 100)) < rate)
    proc = cli("plot", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "figures" / "fig6.png").stat().st_size > 5000
    for penalty in ("off", "high"):  # the belief maps at each error rate, a panel per (filter, rate)
        assert (tmp_path / "figures" / f"beliefs_{penalty}.png").stat().st_size > 5000
    fig6 = (tmp_path / "figures" / "comparison.md").read_text().split("Fig. 6:")[1]
    assert fig6.count("| pf | 35% | high | 3 |") == 1 and "/ 2823 |" in fig6  # the paper's PF off at 35 %: 2823.45
    assert (tmp_path / "figures" / "fig3.pdf").exists()


@pytest.mark.slow  # over 2 s: the quick subset stays under 2 minutes
def test_a_folder_of_two_profiles_and_a_repeated_job_plots_each_profile_once(tmp_path):
    from wfmon.analysis.report import plot_results
    from wfmon.analysis.results import gather

    for folder, profile in (("fig3", "default"), ("fig6", "default"), ("reference", "reference")):
        job = tmp_path / folder / "random"
        job.mkdir(parents=True)
        base = 10.0 if profile == "default" else 20.0
        rows = [{**{c: base + seed for c in COLUMNS}, "controller": "random", "filter": "ekf", "penalty": "off",
                 "over_fire": 0.0, "error_rate": 0.1, "profile": profile, "seed": seed,
                 "config_hash": profile, "policy": ""} for seed in range(3)]
        pd.DataFrame(rows).to_csv(job / "episodes.csv", index=False)
    assert len(gather(tmp_path)) == 6  # fig6's copy of the default job counts once
    names = {p.name for p in plot_results(tmp_path)}
    assert {"fig3_default.png", "fig3_reference.png"} <= names and "fig3.png" not in names
    comparison = (tmp_path / "figures" / "comparison.md").read_text()
    assert "Profile `reference`:" in comparison and comparison.count("| Random | off | 3 |") == 2
    profiles = (tmp_path / "figures" / "profiles.md").read_text().splitlines()
    assert len(profiles) == 3 and profiles[2].startswith("| random | off | 3 / 3 | 11 +- 2 / 21 +- 2 (+10) |")


def test_a_retrained_policy_gets_a_new_config_hash(tmp_path):
    from wfmon.compose.config import compose_config
    from wfmon.jobs.identity import config_hash

    policy = tmp_path / "p.pt"
    policy.write_bytes(b"first weights")
    overrides = ["controller=dqn", f"controller.policy={policy}"]
    first = config_hash(compose_config(overrides))
    assert config_hash(compose_config([*overrides, "seeds=3", "evaluate.n_jobs=1"])) == first
    assert config_hash(compose_config([*overrides, "dqn.head_dense=12"])) == first  # training's, not the job's
    policy.write_bytes(b"retrained weights")
    assert config_hash(compose_config(overrides)) != first
    assert config_hash(compose_config(["controller=random"])) != first


@pytest.mark.slow
@pytest.mark.parametrize("path", sorted(Path(__file__).parents[1].glob("sweeps/*.yaml")), ids=lambda p: p.name)
def test_every_sweep_file_composes(path):
    from wfmon.jobs.plan import load_sweep, validate_jobs

    sweep = load_sweep(path)
    jobs = [job for block in sweep.blocks
            for job in validate_jobs([*sweep.overrides, *(f"{k}={v}" for k, v in block.items())])]
    assert jobs and all(cfg.seeds >= 1 for _, _, cfg in jobs)


@pytest.mark.slow
def test_verify_flies_stored_episodes_again_and_finds_a_changed_number(cli, tmp_path):
    """``wfmon verify`` recomposes each config hash from its record and flies its stored seeds again: the same
    code gives the same numbers to the bit; a float one unit in its last place away counts as rounding (a
    difference with ``--exact``); a stored number that was changed is found; a hash without its record is
    reported as not checked."""
    proc = cli("evaluate", "--multirun", "controller=random,heuristic", "seeds=2", f"evaluate.dir={tmp_path}",
                 *FAST)
    assert proc.returncode == 0, proc.stderr
    same = cli("verify", str(tmp_path), "--seeds", "2")
    assert same.returncode == 0, same.stderr
    assert "2 config hashes reproduce (2 to the bit, 0 to rounding), 0 differ, 0 could not be checked" in same.stdout
    random_csv = next(p for p in tmp_path.rglob("episodes.csv") if "controller=random" in str(p))
    rows = pd.read_csv(random_csv, dtype=str, keep_default_na=False)  # every other value kept as written
    stored = random_csv.read_bytes()
    first = rows.seed == "0"
    rows.loc[first, "wind_x"] = repr(float(np.nextafter(float(rows.loc[first, "wind_x"].iloc[0]), np.inf)))  # 1 ulp
    rows.to_csv(random_csv, index=False)
    rounded = cli("verify", str(tmp_path), "--seeds", "2")
    assert rounded.returncode == 0, rounded.stderr
    assert "2 config hashes reproduce (1 to the bit, 1 to rounding)" in rounded.stdout
    assert cli("verify", str(tmp_path), "--seeds", "2", "--exact").returncode == 1
    second = rows.seed == "1"
    rows.loc[second, "belief_map_error"] = str(float(rows.loc[second, "belief_map_error"].iloc[0]) + 1)
    rows.to_csv(random_csv, index=False)
    changed = cli("verify", str(tmp_path), "--seeds", "2")
    assert changed.returncode == 1
    assert "seed 1 belief_map_error" in changed.stderr and "1 differ" in changed.stdout
    heuristic_dir = next(p.parent for p in tmp_path.rglob("episodes.csv") if "controller=heuristic" in str(p))
    for record in (heuristic_dir / "configs").glob("*.yaml"):
        record.unlink()
    unchecked = cli("verify", str(tmp_path), "--seeds", "2")
    assert "not checked" in unchecked.stdout and "no config record" in unchecked.stdout
    assert "0 config hashes reproduce (0 to the bit, 0 to rounding), 1 differ, 1 could not be checked" in \
        unchecked.stdout and unchecked.returncode == 1
    random_csv.write_bytes(stored)  # nothing differs now, but one hash is still not checkable: no pass
    partial = cli("verify", str(tmp_path), "--seeds", "2")
    assert partial.returncode == 3 and "1 to the bit, 0 to rounding), 0 differ, 1 could not be checked" in \
        partial.stdout


@pytest.mark.slow  # two launches in a process of their own
def test_a_sweep_takes_launcher_overrides_for_a_block_of_one_job_too(cli, tmp_path):
    sweep = tmp_path / "mixed.yaml"
    sweep.write_text(f"dir: {tmp_path / 'out'}\noverrides: [seeds=1]\n"
                     "sweeps:\n  - {controller: random, penalty: 'off,high'}\n  - {controller: heuristic}\n")
    run = cli("evaluate", "--sweep", str(sweep), "hydra.launcher.n_jobs=1", *FAST)
    assert run.returncode == 0, run.stderr  # the one-job block, too, runs on the launcher whose key was given
    assert "3 new, 0 already there" in run.stdout


@pytest.mark.slow  # two sweeps through the real CLI
def test_a_complete_sweep_launches_nothing_and_still_names_the_policies_it_waits_for(cli, tmp_path):
    """Run again, a sweep whose jobs are all stored starts no Hydra launch (each job's ``.hydra/`` files, its log
    and its rows stay as they were: the config hashes the command computes are the jobs' own, group overrides and
    all), and it still warns of the dqn job that waits for its policy."""
    sweep = tmp_path / "again.yaml"
    sweep.write_text(f"dir: {tmp_path / 'out'}\noverrides: [seeds=1]\nsweeps:\n"
                     "  - {controller: random, penalty: 'off,high', 'ekf@reward_ekf': reference}\n"
                     f"  - {{controller: dqn, controller.policy: {tmp_path / 'none.pt'}}}\n")
    first = cli("evaluate", "--sweep", str(sweep), *FAST)
    assert first.returncode == 0, first.stderr
    assert "2 new, 0 already there" in first.stdout and "warning: skipping " in first.stderr
    written = {p: p.stat().st_mtime_ns for p in (tmp_path / "out").rglob("*") if p.is_file()}
    again = cli("evaluate", "--sweep", str(sweep), *FAST)
    assert again.returncode == 0, again.stderr
    assert again.stdout.strip().splitlines()[-1] == f"results: {tmp_path / 'out'}: 0 new, 2 already there"
    assert {p: p.stat().st_mtime_ns for p in (tmp_path / "out").rglob("*") if p.is_file()} == written
    waits = [ln for ln in again.stderr.splitlines() if ln.startswith("warning: skipping ")]
    assert len(waits) == 1 and waits[0].startswith(f"warning: skipping controller.policy={tmp_path / 'none.pt'},"
                                                   f"controller=dqn,") and ": no policy " in waits[0]
