"""Choosing the snapshot on validation seeds: the rule, resuming, and the real command."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
from test_training import TINY, dirs

from wfmon.control.dqn import load_policy
from wfmon.learn.validation import ablation_table, choose, schedule, select_snapshot, summarise


def test_schedule_ends_at_the_run_end():
    assert schedule(1_000_000, 100_000) == [100_000 * k for k in range(1, 11)]
    assert schedule(250, 100) == [100, 200, 250]
    assert schedule(50, 100) == [50]


def test_the_rule_takes_the_best_mean_and_the_earlier_of_a_tie():
    table = pd.DataFrame({"samples": [100, 200, 300], "return_mean": [5.0, 9.0, 9.0]})
    assert choose(table) == 200
    assert choose(table.assign(return_mean=[10.0, 9.0, 9.5])) == 100


def test_selection_flies_each_pair_once_and_resumes(tmp_path):
    flown = []
    returns = {100: [1.0, 2.0], 200: [5.0, 1.0], 300: [2.0, 2.0]}  # means 1.5, 3.0, 2.0

    def fly(path: Path, seed: int, error_rate: float) -> dict:
        flown.append((path.name, seed))
        r = returns[int(path.stem)][seed - 100]
        return {"return_mean": r, "fire_cells_observed": 10 * r, "fire_cells_flown_over": 1, "belief_map_error": 3}

    snaps = {s: tmp_path / f"{s}.pt" for s in (100, 200, 300)}
    for p in snaps.values():
        p.write_bytes(b"x")
    out = tmp_path / "validation.csv"
    first = select_snapshot({100: snaps[100], 200: snaps[200]}, fly, [100, 101], [0.1], out)
    assert first.samples == 200 and len(flown) == 4
    again = select_snapshot(snaps, fly, [100, 101], [0.1], out)  # only the new snapshot flies
    assert flown[4:] == [("300.pt", 100), ("300.pt", 101)]
    assert again.samples == 200 and again.path == snaps[200]
    assert list(again.table.return_mean) == [1.5, 3.0, 2.0]
    assert len(pd.read_csv(out)) == 6


def test_a_missing_snapshot_is_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="snapshot missing"):
        select_snapshot({100: tmp_path / "100.pt"}, lambda p, s, e: {}, [100], [0.1], tmp_path / "v.csv")


def test_selection_at_several_error_rates_takes_the_mean_over_all_and_reads_a_file_without_the_column(tmp_path):
    """Snapshot 200 is the better at 10 % and the worse at 35 %: the mean over both rates decides. A
    validation.csv written before the error_rate column existed holds the camera's rate's rows."""
    returns = {(100, 0.1): 4.0, (100, 0.35): 3.0, (200, 0.1): 6.0, (200, 0.35): 0.0}
    flown = []

    def fly(path: Path, seed: int, error_rate: float) -> dict:
        flown.append((int(path.stem), seed, error_rate))
        r = returns[int(path.stem), error_rate]
        return {"return_mean": r, "fire_cells_observed": r, "fire_cells_flown_over": 0, "belief_map_error": 0}

    snaps = {s: tmp_path / f"{s}.pt" for s in (100, 200)}
    for p in snaps.values():
        p.write_bytes(b"x")
    out = tmp_path / "validation.csv"
    pd.DataFrame({"samples": [100], "seed": [100], "return_mean": [4.0], "fire_cells_observed": [4.0],
                  "fire_cells_flown_over": [0], "belief_map_error": [0]}).to_csv(out, index=False)
    chosen = select_snapshot(snaps, fly, [100], [0.1, 0.35], out, camera_rate=0.1)
    assert (100, 100, 0.1) not in flown and len(flown) == 3  # the old row is the camera's rate's
    assert chosen.samples == 100 and list(chosen.table.return_mean) == [3.5, 3.0]
    assert sorted(pd.read_csv(out)["error_rate"]) == [0.1, 0.1, 0.35, 0.35]


def test_validation_seeds_may_not_reach_the_test_seeds(cli):
    proc = cli("train", "-q", "train.validation_first_seed=50")
    assert proc.returncode == 2 and "validation_first_seed" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


@pytest.mark.slow  # over 2 s: the quick subset stays under 2 minutes
def test_train_paper_writes_the_chosen_snapshot_as_the_policy(cli, tmp_path):
    proc = cli("train", "-q", "train=paper", "train.samples=600", "train.checkpoint_every=200",
                 "train.validate_every=200", "train.validation_seeds=2", *TINY, *dirs(tmp_path))
    assert proc.returncode == 0, proc.stderr
    run, policies = tmp_path / "runs" / "tiny", tmp_path / "policies"
    table = pd.read_csv(run / "validation_table.csv")
    assert list(table.samples) == [200, 400, 600] and table.chosen.sum() == 1
    chosen = int(table.samples[table.chosen].iloc[0])
    assert table.return_mean[table.chosen].iloc[0] == table.return_mean.max()
    _, _, meta = load_policy(policies / "tiny.pt")
    assert meta["chosen"]["samples"] == chosen and meta["samples"] == chosen and meta["chosen"]["of"] == 600
    snap, _, _ = load_policy(run / "snapshots" / f"{chosen}.pt")
    mine, _, _ = load_policy(policies / "tiny.pt")
    for a, b in zip(snap.state_dict().values(), mine.state_dict().values(), strict=True):
        assert torch.equal(a, b)
    assert len(pd.read_csv(policies / "tiny.validation.csv")) == 6 and (policies / "tiny.validation.png").exists()


def test_promote_takes_the_best_validated_training_seed(cli, tmp_path):
    for seed, best in ((0, 10.0), (1, 30.0)):
        stem = tmp_path / f"run_s{seed}"
        stem.with_suffix(".pt").write_bytes(f"policy {seed}".encode())
        pd.DataFrame({"samples": [100, 200], "return_mean": [best - 5, best], "chosen": [False, True]}).to_csv(
            tmp_path / f"run_s{seed}.validation_table.csv", index=False)
        pd.DataFrame({"samples": [100, 200], "seed": [100, 100]}).to_csv(
            tmp_path / f"run_s{seed}.validation.csv", index=False)
    out = tmp_path / "run.pt"
    proc = cli("promote", str(tmp_path / "run_s0.pt"), str(tmp_path / "run_s1.pt"), "-o", str(out))
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes() == b"policy 1" and "validation return 30.0" in proc.stdout
    assert (tmp_path / "run.validation_table.csv").exists()
    (tmp_path / "run_s1.validation_table.csv").unlink()
    bad = cli("promote", str(tmp_path / "run_s0.pt"), str(tmp_path / "run_s1.pt"), "-o", str(out))
    assert bad.returncode == 2 and "run_s1.validation_table.csv" in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1


def test_ablation_pairs_each_run_s_chosen_snapshot_with_the_reference_s(tmp_path):
    from wfmon.learn.validation import ablation_table

    for name, chosen, shift in (("paper", 200, 0.0), ("double", 100, 5.0)):
        pd.DataFrame({"samples": [100, 200], "return_mean": [1.0, 2.0],
                      "chosen": [chosen == 100, chosen == 200]}).to_csv(
            tmp_path / f"{name}.validation_table.csv", index=False)
        rows = [{"samples": s, "seed": seed, "return_mean": 10.0 * seed + shift + (s == chosen),
                 "fire_cells_observed": 1.0, "fire_cells_flown_over": 2.0}
                for s in (100, 200) for seed in (100, 101, 102)]
        pd.DataFrame(rows).to_csv(tmp_path / f"{name}.validation.csv", index=False)
    table = ablation_table({"paper": tmp_path / "paper.pt", "double": tmp_path / "double.pt"}, "paper").set_index("run")
    assert table.loc["double", "snapshot"] == 100 and table.loc["paper", "snapshot"] == 200
    assert table.loc["double", "return_vs_reference"] == pytest.approx(5.0)
    assert table.loc["double", "lo"] == pytest.approx(5.0) and table.loc["paper", "return_vs_reference"] == 0


def test_the_late_average_scores_a_run_by_its_snapshots_from_late_from_on_not_its_best(tmp_path):
    from wfmon.learn.validation import ablation_table

    shifts = {"paper": {100: 0.0, 200: 1.0, 300: 3.0}, "spiky": {100: 50.0, 200: -10.0, 300: -20.0}}
    for name, by_snapshot in shifts.items():
        best = max(by_snapshot, key=by_snapshot.get)
        pd.DataFrame({"samples": list(by_snapshot), "return_mean": list(by_snapshot.values()),
                      "chosen": [s == best for s in by_snapshot]}).to_csv(
            tmp_path / f"{name}.validation_table.csv", index=False)
        rows = [{"samples": s, "seed": seed, "return_mean": 10.0 * seed + shift,
                 "fire_cells_observed": 1.0, "fire_cells_flown_over": 2.0}
                for s, shift in by_snapshot.items() for seed in (100, 101, 102)]
        pd.DataFrame(rows).to_csv(tmp_path / f"{name}.validation.csv", index=False)
    policies = {"paper": tmp_path / "paper.pt", "spiky": tmp_path / "spiky.pt"}
    table = ablation_table(policies, "paper", late_from=200).set_index("run")
    assert table.loc["spiky", "return_vs_reference"] == pytest.approx(50.0 - 3.0)  # best against best
    assert table.loc["spiky", "late_vs_reference"] == pytest.approx(-15.0 - 2.0)  # 200 and 300 only
    assert table.loc["spiky", "late_hi"] < 0 and table.loc["paper", "late_vs_reference"] == 0
    assert "late_return" not in ablation_table(policies, "paper").columns
    with pytest.raises(ValueError, match="paper.validation.csv has no snapshot at or after 400"):
        ablation_table(policies, "paper", late_from=400)


def test_training_episodes_draw_their_error_rate_from_their_seed_and_the_particle_filter_follows_it():
    from wfmon.compose.build import make_training_episodes, make_world
    from wfmon.compose.config import load_config
    from wfmon.learn.episodes import EpisodeBatch, error_rate_for

    rates = [error_rate_for(seed, (0.1, 0.35)) for seed in range(1_000_000, 1_000_200)]
    assert 0.1 <= min(rates) < 0.13 and 0.32 < max(rates) <= 0.35 and len(set(rates)) == 200
    assert error_rate_for(1_000_000, (0.2, 0.3)) == pytest.approx(0.2 + (rates[0] - 0.1) * 0.1 / 0.25)  # one draw
    _, cfg = load_config(["filter=pf", "pf.particles=4", "train.error_rate_range=[0.1,0.35]", *TINY])
    batch = EpisodeBatch(make_training_episodes(cfg), 8, make_world(cfg), cfg.dqn, 0, cfg.train.error_rate_range)
    batch.begin()
    first = batch.next_seed - 8
    for k, episode in enumerate(batch.slots):
        rate = error_rate_for(first + k, (0.1, 0.35))
        assert episode.env.camera_params.error_rate == rate
        assert episode.filters.belief.params == cfg.pf.for_camera(rate)
    plain = EpisodeBatch(make_training_episodes(cfg), 2, make_world(cfg), cfg.dqn, 0)
    plain.begin()
    assert {e.env.camera_params.error_rate for e in plain.slots} == {cfg.camera.error_rate}
    accuracy = {e.filters.belief.params.obs_accuracy for e in batch.slots}
    assert accuracy != {plain.slots[0].filters.belief.params.obs_accuracy}


@pytest.mark.slow  # over 2 s: the quick subset stays under 2 minutes
def test_train_wfmon_validates_each_snapshot_at_both_error_rates(cli, tmp_path):
    proc = cli("train", "-q", "train=wfmon", "train.samples=400", "train.checkpoint_every=200",
               "train.validate_every=200", "train.validation_seeds=2", *TINY, *dirs(tmp_path))
    assert proc.returncode == 0, proc.stderr
    rows = pd.read_csv(tmp_path / "policies" / "tiny.validation.csv")
    assert sorted(set(zip(rows.samples, rows.error_rate, strict=True))) == [(200, 0.1), (200, 0.35), (400, 0.1),
                                                                            (400, 0.35)]
    assert len(rows) == 8
    _, _, meta = load_policy(tmp_path / "policies" / "tiny.pt")
    assert meta["chosen"]["error_rates"] == [0.1, 0.35]


def test_wfmon_ablation_pairs_runs_on_their_seeds_and_writes_the_table_and_the_figure(cli, tmp_path):
    for name, shift in (("nearest", 0.0), ("channel", 5.0)):
        rows = pd.DataFrame([{"samples": s, "seed": seed, "error_rate": 0.1, "return_mean": seed + shift * (s == 200),
                              "fire_cells_observed": 100.0 + seed + shift, "fire_cells_flown_over": 1.0,
                              "belief_map_error": 50.0 - shift} for s in (100, 200) for seed in (100, 101, 102)])
        rows.to_csv(tmp_path / f"{name}.validation.csv", index=False)
        summarise(rows).assign(chosen=lambda t: t.samples == 200).to_csv(tmp_path / f"{name}.validation_table.csv",
                                                                         index=False)
    out = tmp_path / "ablation"
    proc = cli("ablation", str(tmp_path / "nearest.pt"), str(tmp_path / "channel.pt"), "--late-from", "100",
               "-o", str(out))
    assert proc.returncode == 0, proc.stderr
    table = pd.read_csv(out.with_suffix(".csv")).set_index("run")
    assert table.loc["channel", "return_vs_reference"] == pytest.approx(5.0)
    assert table.loc["channel", "observed_vs_reference"] == pytest.approx(5.0)
    assert table.loc["channel", "map_error_vs_reference"] == pytest.approx(-5.0)
    assert table.loc["channel", "late_vs_reference"] == pytest.approx(2.5) and out.with_suffix(".png").exists()
    bad = cli("ablation", str(tmp_path / "nearest.pt"), str(tmp_path / "gone.pt"))
    assert bad.returncode == 2 and "gone.validation" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1


def test_a_seed_flown_at_two_error_rates_counts_once_and_ablation_pairs_it_with_a_one_rate_run(tmp_path):
    """A train=wfmon run's validation (each seed at 10 % and 35 %) against a train=paper run's (10 % only): the
    seeds are counted once, the interval is over seeds, and the pairing is by seed (over its rates' mean). A
    NaN map error leaves that metric's pairing out, not the table."""
    rates = {"paper": [0.1], "wfmon": [0.1, 0.35]}
    for name, levels in rates.items():
        rows = pd.DataFrame([{"samples": 100, "seed": seed, "error_rate": rate,
                              "return_mean": seed + (10.0 if rate == 0.35 else 0.0) + (name == "wfmon"),
                              "fire_cells_observed": 1.0, "fire_cells_flown_over": 1.0, "belief_map_error": np.nan}
                             for seed in (100, 101, 102, 103) for rate in levels])
        rows.to_csv(tmp_path / f"{name}.validation.csv", index=False)
        summarise(rows).assign(chosen=True).to_csv(tmp_path / f"{name}.validation_table.csv", index=False)
    table = pd.read_csv(tmp_path / "wfmon.validation_table.csv")
    assert table.seeds.tolist() == [4] and table.return_mean.tolist() == [101.5 + 1 + 5]
    half = 3.182446 * np.std([106, 107, 108, 109], ddof=1) / 2  # t(3) over the 4 seeds' means, not 8 rows
    assert table.return_ci95.iloc[0] == pytest.approx(half, rel=1e-4)
    out = ablation_table({"paper": tmp_path / "paper.pt", "wfmon": tmp_path / "wfmon.pt"}, "paper").set_index("run")
    assert out.loc["wfmon", "return_vs_reference"] == pytest.approx(6.0) and out.loc["wfmon", "seeds"] == 4
    assert np.isnan(out.loc["wfmon", "map_error_vs_reference"])
