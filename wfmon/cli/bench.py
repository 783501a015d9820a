"""``wfmon bench``: the benchmark table, and its comparison with an earlier one (:mod:`wfmon.bench.suite`)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from wfmon.app.user_errors import fail, reported
from wfmon.cli.base import app


@app.command()
def bench(
    out: Annotated[Path, typer.Option("--out", "-o", help="CSV of the timings.")] = Path("results/bench.csv"),
    only: Annotated[list[str] | None, typer.Option("--only", help="Run only these benchmarks (repeatable).")] = None,
    scale: Annotated[float, typer.Option(help="Multiply every repeat count (> 0).")] = 1.0,
    all_: Annotated[bool, typer.Option("--all", help="Also the slow ones (network sizes, grid 400, sweeps: "
                                                     "many minutes).")] = False,
    compare: Annotated[Path | None, typer.Option("--compare", help="A bench CSV to compare against: prints "
                                                                    "new/old per benchmark (no run).")] = None,
) -> None:
    """Time the hot paths (medians of interleaved repeats, each beside a reference); print a table; write a CSV.

    Example: wfmon bench --only train_sample -o /tmp/new.csv && wfmon bench --compare results/bench.csv -o /tmp/new.csv
    """
    import pandas as pd

    from wfmon.bench.suite import BENCHMARKS, run_benchmarks
    from wfmon.files import check_writable, write_csv

    if compare is not None:
        _compare(compare, out)
        return
    if not (scale > 0 and math.isfinite(scale)):
        fail(f"--scale={scale} must be a finite number > 0")
    names = [b.name for b in BENCHMARKS]
    unknown = [n for n in (only or []) if n not in names]
    if unknown:
        fail(f"unknown benchmark {unknown[0]!r}; choose from {', '.join(names)}")
    with reported(out):
        check_writable(out)
    chosen = [b for b in BENCHMARKS if b.name in only] if only else [b for b in BENCHMARKS if all_ or not b.slow]
    typer.echo(f"{'benchmark':<24} {'median':>11} {'p10':>11} {'p90':>11} {'ratio':>7} {'target':>7}  n    load")
    rows = []
    for t in run_benchmarks(chosen, scale=scale):
        mark = {True: "ok", False: "OVER", None: "  "}[t.within_target]
        ratio = f"{t.ratio:7.2f}" if t.ratio is not None else f"{'-':>7}"
        target = (f"{t.target_ratio:7.2f}" if t.target_ratio is not None
                  else _fmt(t.target, t.unit).strip().rjust(7) if t.target is not None else f"{'-':>7}")
        typer.echo(f"{t.name:<24} {_fmt(t.median, t.unit)} {_fmt(t.p10, t.unit)} {_fmt(t.p90, t.unit)} {ratio} "
                   f"{target}  {t.repeats:<4} {t.load_1m:<5} {mark}  {t.description}"
                   + (f" / against: {t.reference}" if t.reference else "") + (f" / {t.note}" if t.note else ""))
        rows.append({"benchmark": t.name, "description": t.description, "median": round(t.median, 2),
                     "p10": round(t.p10, 2), "p90": round(t.p90, 2), "unit": t.unit, "repeats": t.repeats,
                     "reference": t.reference,
                     "reference_median": None if t.reference_median is None else round(t.reference_median, 2),
                     "ratio": None if t.ratio is None else round(t.ratio, 3), "target": t.target,
                     "target_ratio": None if t.target_ratio is None else round(t.target_ratio, 3),
                     "within_target": t.within_target, "load_1m": t.load_1m, "note": t.note})
        with reported(out):  # after every row: a long run killed late keeps what it measured
            write_csv(pd.DataFrame(rows), out)
    typer.echo(f"wrote {out}")


def _read_bench(path: Path):
    import pandas as pd

    with reported(path, "read"):
        try:
            frame = pd.read_csv(path)
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
            fail(f"cannot read {path}: {' '.join(str(exc).split())}")
    if "median" not in frame and "median_us" in frame:  # the format before ratios
        frame = frame.rename(columns={"median_us": "median"}).assign(unit="us")
    if not {"benchmark", "median"} <= set(frame.columns):
        fail(f"{path} is not a wfmon bench CSV (no benchmark and median columns)")
    return frame.set_index("benchmark")


def _compare(old_path: Path, new_path: Path) -> None:
    """Print new/old for every benchmark the two CSVs share."""
    old, new = _read_bench(old_path), _read_bench(new_path)
    shared = [name for name in new.index if name in old.index]
    if not shared:
        fail(f"{old_path} and {new_path} share no benchmark")
    typer.echo(f"{'benchmark':<24} {'old':>11} {'new':>11} {'new/old':>8}")
    for name in shared:
        unit = str(new.loc[name].get("unit", "us"))
        o, n = float(old.loc[name, "median"]), float(new.loc[name, "median"])
        typer.echo(f"{name:<24} {_fmt(o, unit)} {_fmt(n, unit)} {n / o:8.3f}")


def _fmt(value: float, unit: str = "us") -> str:
    if unit in ("x", "s"):  # ratios and start-up times are read to the hundredth
        return f"{value:8.2f} {unit:<2}"
    if unit != "us":
        return f"{value:8.1f} {unit:<2}"
    us = value
    if us >= 1e6:
        return f"{us / 1e6:9.2f} s"
    if us >= 1e3:
        return f"{us / 1e3:8.2f} ms"
    return f"{us:8.1f} us"
