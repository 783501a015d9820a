"""The real commands, run in subprocesses with tiny budgets."""

import os

import pandas as pd
import pytest
from PIL import Image


@pytest.mark.slow  # over 2 s: the quick subset stays under 2 minutes
def test_simulate_writes_a_gif_and_a_trace(cli, tmp_path):
    proc = cli("simulate", "-q", "seed=2", "time_limit_s=20", f"out_dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr
    trace = pd.read_csv(tmp_path / "trace.csv")
    assert list(trace.columns[:9]) == ["decision", "time_s", "fire_step", "burning_cells", "aircraft", "x_m", "y_m",
                                       "heading_deg", "bank_deg"]
    assert len(trace) == 2 * 41  # decisions 0..40, two aircraft
    assert set(trace.bank_deg.abs().round(6) % 5) == {0}
    gif = Image.open(tmp_path / "episode.gif")
    assert gif.n_frames == 9  # one frame per 2.5 s, the first included
    assert (tmp_path / "config.yaml").read_text().count("  error_rate: ") == 1  # the camera's, written once
    assert "decisions" in proc.stdout


def test_simulate_profile_paper_text_decides_at_10hz(cli, tmp_path):
    proc = cli("simulate", "-q", "profile=paper_text", "time_limit_s=5", "render.gif=false", f"out_dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr
    assert len(pd.read_csv(tmp_path / "trace.csv")) == 2 * 51
    assert not (tmp_path / "episode.gif").exists()


def test_bench_writes_its_table(cli, tmp_path):
    out = tmp_path / "bench.csv"
    proc = cli("bench", "--only", "fire_step", "--only", "camera_observe", "--scale", "0.01", "-o", str(out))
    assert proc.returncode == 0, proc.stderr
    table = pd.read_csv(out)
    assert list(table.benchmark) == ["fire_step", "camera_observe"]
    assert (table["median"] > 0).all() and set(table.unit) == {"us"}
    fire = table.set_index("benchmark").loc["fire_step"]
    assert fire.reference == "plain NumPy fire step" and fire.ratio == pytest.approx(
        fire["median"] / fire.reference_median, rel=1e-2, abs=5e-4)  # written to 3 decimals
    assert table.load_1m.notna().all()
    old = tmp_path / "old.csv"
    pd.DataFrame({"benchmark": ["fire_step"], "median_us": [2 * fire["median"]]}).to_csv(old, index=False)
    proc = cli("bench", "--compare", str(old), "-o", str(out))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[1].split()[-1] == "0.500"  # new/old


def test_bench_rejects_bad_input(cli, tmp_path):
    for args in (["--scale", "-1"], ["--only", "nope"]):
        proc = cli("bench", *args, "-o", str(tmp_path / "b.csv"))
        assert proc.returncode == 2 and proc.stderr.startswith("error:") and len(proc.stderr.splitlines()) == 1


@pytest.mark.slow
def test_simulate_with_each_filter_prints_the_four_metrics(cli, tmp_path):
    widths = {}
    for kind in ("none", "ekf", "pf"):
        out = tmp_path / kind
        proc = cli("simulate", "-q", "seed=1", "time_limit_s=10", f"filter={kind}", f"out_dir={out}")
        assert proc.returncode == 0, proc.stderr
        for name in ("fire cells flown over", "fire cells observed", "belief map error", "wind error"):
            assert name in proc.stdout
        widths[kind] = Image.open(out / "episode.gif").size[0]
    assert "belief map error       nan" in cli("simulate", "-q", "time_limit_s=1", "filter=none", "render.gif=false",
                                                f"out_dir={tmp_path / 'n'}").stdout
    # Panels: fire and fuel; + belief and particle winds (EKF with its passive PF, or the PF).
    assert widths["none"] < widths["ekf"] == widths["pf"]


def test_simulate_rejects_an_unknown_filter(cli, tmp_path):
    proc = cli("simulate", "filter=kalman", f"out_dir={tmp_path}")
    assert proc.returncode == 2 and "filter/kalman" in proc.stderr and len(proc.stderr.splitlines()) == 1


@pytest.mark.slow  # two processes: the quick subset stays under 2 minutes
@pytest.mark.parametrize("flag", ["--info", "--cfg"])
def test_a_reader_that_goes_away_ends_the_command_quietly(flag):
    """``wfmon evaluate --info | head``: once the pipe's reader has closed it, the command ends without a
    traceback (logging's, or the interpreter's at its last flush): status 1, as Click gives inside a command,
    whichever write met the closed pipe first."""
    from cli_run import start

    reader, writer = os.pipe()
    os.close(reader)  # gone before the command starts: no race between its first line and the close
    try:
        proc = start("evaluate", flag, *(["job"] if flag == "--cfg" else []), stdout=writer)
    finally:
        os.close(writer)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 1, err
    assert "Traceback" not in err and "Logging error" not in err and "Exception ignored" not in err, err
