"""The documentation names only what exists, and its numbers are its results files' numbers.

**A number from a results file carries its source.** Right after it, a page writes an HTML comment (hidden
when rendered): ``<!-- PATH: EXPRESSION -->``, e.g. ``131 us<!-- results/bench.csv: median["fire_step"] -->``,
``29<!-- sweeps/fig3.yaml: jobs --> x 100<!-- : seeds -->`` (an empty path: the file of the comment before it
on the line). The test evaluates EXPRESSION over the file and compares it with the last number before the
comment, as the page rounds it (``131`` within 0.5, ``0.094`` within 0.0005, ``80k`` is 80,000; ``~ 50`` at
the end allows 50); an expression giving n values checks the n numbers before it, in order. On failure it
names page, line, number, file and value. What an expression sees: a CSV's columns as Series (indexed by the
first column where that is unique: ``bench.csv`` by benchmark, ``*.validation_table.csv`` by samples),
``rows``, ``where(column=value, ...)`` (lists and ranges match any of theirs; ``superseded`` rows only when
asked, ``superseded=True``), ``mean``, ``ci95``, ``number(text, k)`` (the k-th number of a text, e.g. a bench
note); in a ``*.curve.csv`` also ``wall_min`` (the run's minutes over its sessions), in a
``*.validation_table.csv`` ``ablation(reference, late_from)`` (its row of
``wfmon.learn.validation.ablation_table``); for a sweep file ``jobs`` (as ``wfmon evaluate --sweep`` expands
its blocks) and ``seeds``; for a generated report (``results/**/figures/*.md``) ``grab(pattern, after=text)``.
Tables that ``wfmon plot`` writes are best linked; a number copied from one carries a ``grab``. A number no
file holds (a one-off run's timing) gives its date and command instead. Also checked: every export (``X.csv``
beside ``X_summary.csv``) holds exactly its folder's episodes, and the env example of README.md and docs/rl.md
prints what the page says.

Names that must exist, checked without importing wfmon (module names are resolved by importlib's path finder,
attributes by reading the module's source):

1. every relative markdown link or image, ``[text](target)`` or ``![alt](target)``, names a file or folder that
   exists relative to the page (``#anchor`` stripped; an anchor into a markdown page must match one of its
   headings, as GitHub makes them);
2. every ``*.py`` path in inline code or a code block exists relative to the repository root
   (``tests/test_x.py::test_y`` also names a test function that the file defines); a bare file name
   (``fire.py``) must exist somewhere in the package or the tests;
3. every ``wfmon.x.y`` in inline code is a module, or a module and one of its top-level names, and so is every
   ``from wfmon.x import a, b``, ``import wfmon.x`` and ``python -m wfmon.x`` in the code.
"""

from __future__ import annotations

import ast
import importlib.machinery
import importlib.util
import re
import subprocess
import sys
import unicodedata
from functools import cache
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), ROOT / "sweeps" / "README.md"]

FENCE = re.compile(r"^(```|~~~)[^\n]*\n.*?^\1[ \t]*$", re.S | re.M)
INLINE = re.compile(r"(?<!`)`([^`]+)`(?!`)")
LINK = re.compile(r"!?\[((?:[^\[\]]|\[[^\]]*\])*)\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
PY_PATH = re.compile(r"(?<![\w./-])([\w][\w./-]*\.py)(?:::(\w+))?(?![\w])")
DOTTED = re.compile(r"wfmon(?:\.[A-Za-z_]\w*)*")
FROM_IMPORT = re.compile(r"\bfrom\s+(wfmon(?:\.\w+)*)\s+import\s+(\w+(?:\s+as\s+\w+)?(?:\s*,\s*\w+(?:\s+as\s+\w+)?)*)")
PLAIN_IMPORT = re.compile(r"(?:^|[;\s\"'])import\s+(wfmon(?:\.\w+)*)")
RUN_MODULE = re.compile(r"(?:^|\s)-m\s+(wfmon(?:\.\w+)*)")
EXTERNAL = ("http://", "https://", "mailto:", "ftp://")
COMMENT = re.compile(r"<!--.*?-->", re.S)
CHECK = re.compile(r"<!--\s*(?P<source>\S*?):\s(?P<expression>.*?)-->", re.S)
NUMBER = re.compile(r"(?<![\w.])(?:(?<![\w.)\]>%+-])[-+])?(?:\d{1,3}(?:,\d{3})+|\d+)(?:\.(?P<decimals>\d+))?"
                    r"(?:e(?P<exponent>[-+]?\d+))?(?P<thousands>k(?![A-Za-z]))?")
"""A number as pages write it: ``1,045``, ``-0.423``, ``8e-5``, ``80k`` (80,000); a sign only after a space or
an opening bracket (``0.9-1.6x`` is 0.9 and 1.6)."""
TOLERANCE = re.compile(r"\s~\s*(?P<tolerance>[\d.e+-]+)\s*$")


def rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


def blank(match: re.Match) -> str:
    """The match's text as spaces, its newlines kept: positions in the page stay where they were."""
    return re.sub(r"[^\n]", " ", match.group(0))


def split_code(text: str) -> tuple[str, str, list[str], list[str]]:
    """The page without its code blocks, the same without its inline code too (both blanked in place, so
    positions are the page's), its fenced code blocks and its inline code spans."""
    blocks = [m.group(0) for m in FENCE.finditer(text)]
    outside_blocks = COMMENT.sub(blank, FENCE.sub(blank, text))  # a number's check is no link and no code
    spans = [m.group(1) for m in INLINE.finditer(outside_blocks)]
    prose = INLINE.sub(blank, outside_blocks)
    return outside_blocks, prose, blocks, spans


def slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, markup and punctuation dropped, spaces to hyphens."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link in a heading keeps its text
    text = text.replace("`", "").strip().lower()
    kept = "".join(ch for ch in text if ch in " -_" or unicodedata.category(ch)[0] in "LN")
    return kept.replace(" ", "-")


@cache
def anchors(page: Path) -> frozenset[str]:
    outside_blocks, _, _, _ = split_code(page.read_text(encoding="utf-8"))
    seen: dict[str, int] = {}
    found = set()
    for m in re.finditer(r"^#{1,6}[ \t]+(.+?)[ \t#]*$", outside_blocks, re.M):
        base = slug(m.group(1))
        n = seen.get(base, 0)
        seen[base] = n + 1
        found.add(base if n == 0 else f"{base}-{n}")
    return frozenset(found)


def bad_links(page: Path) -> list[str]:
    text = page.read_text(encoding="utf-8")
    _, prose, _, _ = split_code(text)
    bad = []
    for m in LINK.finditer(prose):
        target, shown = m.group(2), " ".join(text[m.start():m.end()].split())
        if target.lower().startswith(EXTERNAL):
            continue
        path_part, _, anchor = target.partition("#")
        where = (page.parent / path_part).resolve() if path_part else page
        if not where.exists():
            bad.append(f"{rel(page)}: link {shown}: {path_part} does not exist")
        elif anchor and where.suffix == ".md" and anchor not in anchors(where):
            bad.append(f"{rel(page)}: link {shown}: {rel(where)} has no heading #{anchor}")
    return bad


@cache
def python_files() -> dict[str, list[Path]]:
    by_name: dict[str, list[Path]] = {}
    for folder in ("wfmon", "tests", "conf", "examples"):
        for path in (ROOT / folder).rglob("*.py"):
            by_name.setdefault(path.name, []).append(path)
    return by_name


@cache
def top_level_names(path: Path) -> frozenset[str]:
    """Names a module defines at its top level (functions, classes, assignments, imports, ``__all__``)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()

    def visit(body):
        for node in body:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                names.add(node.name)
            elif isinstance(node, (ast.Assign, ast.AnnAssign, ast.AugAssign)):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                for target in targets:
                    names.update(n.id for n in ast.walk(target) if isinstance(n, ast.Name))
                if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets) and node.value is not None:
                    names.update(e.value for e in ast.walk(node.value)
                                 if isinstance(e, ast.Constant) and isinstance(e.value, str))
            elif isinstance(node, (ast.Import, ast.ImportFrom)):
                names.update((a.asname or a.name).split(".")[0] for a in node.names)
            elif isinstance(node, (ast.If, ast.Try, ast.With)):
                visit(node.body)
                for extra in ("orelse", "finalbody"):
                    visit(getattr(node, extra, []))
                for handler in getattr(node, "handlers", []):
                    visit(handler.body)

    visit(tree.body)
    return frozenset(names)


@cache
def module_spec(name: str):
    """The spec of module ``name`` found on disk from the repository root (no import runs), else None."""
    spec, path = None, [str(ROOT)]
    for part in name.split("."):
        if path is None:
            return None
        spec = importlib.machinery.PathFinder.find_spec(part, path)
        if spec is None:
            break
        locations = spec.submodule_search_locations
        path = list(locations) if locations is not None else None
    else:
        return spec
    try:  # not laid out on disk as its name (wfmon.conf is conf/): ask the import system itself
        return importlib.util.find_spec(name)
    except (ImportError, ValueError):
        return None


def has_name(module: str, attribute: str) -> bool:
    if module_spec(f"{module}.{attribute}") is not None:  # a submodule
        return True
    spec = module_spec(module)
    origin = getattr(spec, "origin", None)
    if not origin or not origin.endswith(".py"):
        return False
    return attribute in top_level_names(Path(origin))


def bad_module(name: str) -> str | None:
    """Why ``name`` is neither a module nor a module's top-level name (None if it is one)."""
    if module_spec(name) is not None:
        return None
    module, _, attribute = name.rpartition(".")
    if module and module_spec(module) is not None:
        return None if has_name(module, attribute) else f"{module} has no {attribute}"
    return "no such module"


def bad_code_names(page: Path) -> list[str]:
    _, _, blocks, spans = split_code(page.read_text(encoding="utf-8"))
    bad = []
    for code in [*spans, *blocks]:
        for m in PY_PATH.finditer(code):
            path, test = m.group(1), m.group(2)
            if "/" in path:
                target = ROOT / path
                if not target.is_file():
                    bad.append(f"{rel(page)}: `{m.group(0)}`: {path} does not exist")
                elif test and test not in top_level_names(target):
                    bad.append(f"{rel(page)}: `{m.group(0)}`: {path} defines no {test}")
            elif path not in python_files():
                bad.append(f"{rel(page)}: `{path}`: no file of that name in wfmon/, tests/, conf/ or examples/")
        for m in FROM_IMPORT.finditer(code):
            module = m.group(1)
            if (why := bad_module(module)) is not None:
                bad.append(f"{rel(page)}: `from {module} import ...`: {module}: {why}")
                continue
            for item in m.group(2).split(","):
                attribute = item.split()[0]
                if not has_name(module, attribute):
                    bad.append(f"{rel(page)}: `from {module} import {attribute}`: {module} has no {attribute}")
        for pattern in (PLAIN_IMPORT, RUN_MODULE):
            for m in pattern.finditer(code):
                if module_spec(m.group(1)) is None:
                    bad.append(f"{rel(page)}: `{m.group(0).strip()}`: no such module {m.group(1)}")
    for span in spans:
        text = span.strip()
        if text.startswith("wfmon.") and "(" not in text:
            name = DOTTED.match(text).group(0)
            if (why := bad_module(name)) is not None:
                bad.append(f"{rel(page)}: `{span}`: {name}: {why}")
    return bad


# -- numbers tied to their results files -------------------------------------------------------------------------
def values(value) -> list[float]:
    """An expression's result as the list of numbers it gives: a number, a Series, a list, or a frame's rows
    one after another (``where(...)[["samples", "return_mean"]]``)."""
    if isinstance(value, Rows):
        value = value.frame
    if isinstance(value, pd.DataFrame):
        return [float(v) for v in value.to_numpy().ravel()]
    if isinstance(value, (pd.Series, pd.Index, list, tuple)) or getattr(value, "ndim", 0):
        return [float(v) for v in (value.tolist() if hasattr(value, "tolist") else value)]
    return [float(value)]


class Rows:
    """Rows of a CSV whose columns read as attributes first (``where(...).median`` is the column, not the method)."""

    def __init__(self, frame: pd.DataFrame):
        self.frame = frame

    def __getattr__(self, name: str):
        return self.frame[name] if name in self.frame.columns else getattr(self.frame, name)

    def __getitem__(self, key):
        return self.frame[key]

    def __len__(self) -> int:
        return len(self.frame)


def csv_names(path: Path) -> dict:
    """What an expression sees of a CSV (see the module docstring)."""
    frame = pd.read_csv(path, low_memory=False)
    first = frame.columns[0]
    if frame[first].is_unique:
        frame = frame.set_index(first, drop=False)

    def where(**conditions) -> Rows:
        if "superseded" in frame.columns:
            conditions.setdefault("superseded", False)
        keep = pd.Series(True, index=frame.index)
        for key, value in conditions.items():
            many = isinstance(value, (list, tuple, range, set))
            keep &= frame[key].isin(list(value)) if many else frame[key] == value
        return Rows(frame[keep])

    names = {**{c: frame[c] for c in frame.columns if str(c).isidentifier()}, "rows": Rows(frame), "where": where,
             "mean": lambda column: column.mean(), "ci95": ci95}
    if path.name.endswith(".curve.csv"):
        names["wall_min"] = run_minutes(frame["wall_s"])
    if path.name.endswith(".validation_table.csv"):
        names["ablation"] = lambda reference, late_from=None: ablation_row(path, reference, late_from)
    return names


def ci95(column: pd.Series) -> float:
    """The 95 % t interval's half-width of a column's mean, as ``wfmon export``'s summaries give it."""
    from scipy.stats import t

    n = column.count()
    return float(t.ppf(0.975, n - 1) * column.std() / n ** 0.5)


def run_minutes(wall_s: pd.Series) -> float:
    """A training's wall time from its curve, in minutes, over all its sessions: a run resumed before resumes
    were exact starts its ``wall_s`` again near 0."""
    ends = wall_s[wall_s.diff().shift(-1) < 0]
    return float(ends.sum() + wall_s.iloc[-1]) / 60


@cache
def ablation_row(table: Path, reference: str, late_from: int | None) -> pd.Series:
    """The run's row of ``wfmon.learn.validation.ablation_table`` against the run ``reference`` beside it."""
    from wfmon.learn.validation import ablation_table

    run = table.with_name(table.name.replace(".validation_table.csv", ".pt"))
    rows = ablation_table({"run": run, "reference": run.with_name(f"{reference}.pt")}, "reference", late_from)
    return rows.set_index("run").loc["run"]


def sweep_names(path: Path) -> dict:
    """A sweep file's ``jobs`` (its blocks expanded as ``wfmon evaluate --sweep`` expands them) and ``seeds``."""
    from wfmon.jobs.plan import expand, load_sweep

    sweep = load_sweep(path)
    jobs = sum(len(expand([f"{k}={v}" for k, v in block.items()])) for block in sweep.blocks)
    seeds = [int(o.split("=", 1)[1]) for o in sweep.overrides if o.startswith("seeds=")]
    return {"jobs": jobs, **({"seeds": seeds[-1]} if seeds else {})}


def report_names(path: Path) -> dict:
    """A generated markdown report's ``text`` and ``grab(pattern, after, group)``: the group of the first match
    after ``after``, as a number."""
    text = path.read_text(encoding="utf-8")

    def grab(pattern: str, after: str = "", group: int = 1) -> float:
        start = text.index(after) if after else 0
        m = re.compile(pattern, re.S).search(text, start)
        if m is None:
            raise ValueError(f"no {pattern!r} after {after!r}")
        return float(m.group(group).replace(",", ""))

    return {"text": text, "grab": grab}


@cache
def source_names(path: Path) -> dict:
    """What a check's expression sees of the file ``path`` (see the module docstring)."""
    if path.suffix == ".csv":
        names = csv_names(path)
    elif path.suffix == ".yaml":
        names = sweep_names(path)
    elif path.suffix == ".md":
        names = report_names(path)
    else:
        raise ValueError(f"no reader for {path.suffix} files")
    return {"__builtins__": {}, "len": len, "min": min, "max": max, "sum": sum, "abs": abs, "round": round,
            "range": range, "float": float, "number": number, **names}


def number(text: str, k: int = 0) -> float:
    """The ``k``-th number written in ``text`` (a bench row's note: ``number(note["train_sample"], 1)``)."""
    return float(list(NUMBER.finditer(str(text)))[k].group(0).replace(",", ""))


def written(number: re.Match) -> tuple[float, float]:
    """A number as the page writes it, and how far a value may be from it: half its last written digit."""
    scale = 1000.0 if number.group("thousands") else 1.0
    decimals = len(number.group("decimals") or "")
    value = float(number.group(0).rstrip("k").replace(",", "")) * scale
    return value, 0.5 * scale * 10.0 ** (int(number.group("exponent") or 0) - decimals)


def checks(page: Path) -> list[tuple[int, list[re.Match], str, str]]:
    """Each check in the page, outside code blocks: (line, the numbers before it on its line, after the check
    before it, its file, its expression)."""
    text = FENCE.sub(blank, page.read_text(encoding="utf-8"))
    closed = COMMENT.sub(lambda c: re.sub(r"[^\n]", ">", c.group(0)), text)  # no numbers in the checks themselves
    found, last = [], {}
    for m in CHECK.finditer(text):
        line = text.count("\n", 0, m.start()) + 1
        line_start = text.rfind("\n", 0, m.start()) + 1
        start = max(line_start, last.get(line, (0, ""))[0])
        numbers = [n for n in NUMBER.finditer(closed, line_start, m.start()) if n.start() >= start]
        source = m.group("source") or last.get(line, (0, ""))[1]
        last[line] = (m.end(), source)
        found.append((line, numbers, source, m.group("expression").strip()))
    return found


def bad_numbers(page: Path) -> list[str]:
    """Every check of the page whose numbers its file does not give (see the module docstring)."""
    bad = []
    for line, numbers, source, expression in checks(page):
        where = f"{rel(page)}:{line}: "
        tolerance = TOLERANCE.search(expression)
        expression = expression[:tolerance.start()] if tolerance else expression
        shown = numbers[-1].group(0) if numbers else "?"
        path = ROOT / source
        if not source or not path.is_file():
            bad.append(f"{where}{shown}: no file {source!r} to check it against")
            continue
        try:
            expected = values(eval(expression, source_names(path)))  # the page's own expression
        except Exception as exc:  # any error in a page's expression is the page's mistake: report it
            bad.append(f"{where}{shown}: {source}: {expression}: {type(exc).__name__}: {exc}")
            continue
        if len(numbers) < len(expected) or not expected:
            bad.append(f"{where}{len(numbers)} numbers before the check, but {source} gives {len(expected)} "
                       f"({expression})")
            continue
        for number, value in zip(numbers[len(numbers) - len(expected):], expected):
            stated, limit = written(number)
            limit = float(tolerance.group("tolerance")) if tolerance else limit
            if not abs(value - stated) <= limit * (1 + 1e-9) + 1e-12:
                bad.append(f"{where}the page says {number.group(0)}, but {source} gives {value:.6g} ({expression})")
    return bad


def export_folder(export: Path) -> Path:
    """The results folder an export was gathered from: ``results/X/all.csv`` from ``results/X``, else its stem's."""
    return export.parent if export.stem == "all" else export.with_suffix("")


def stale_exports() -> list[str]:
    """Exports (``wfmon export``'s CSVs beside a ``_summary.csv``) that do not hold their folder's episodes."""
    bad = []
    for summary in sorted((ROOT / "results").rglob("*_summary.csv")):
        export = summary.with_name(summary.name.replace("_summary.csv", ".csv"))
        folder = export_folder(export)
        if not export.is_file() or not folder.is_dir():
            continue
        keys = ["config_hash", "seed"]
        held = set(map(tuple, pd.read_csv(export, usecols=keys).to_numpy().tolist()))
        flown = set()
        for path in folder.rglob("episodes.csv"):
            flown |= set(map(tuple, pd.read_csv(path, usecols=keys).to_numpy().tolist()))
        counted = int(pd.read_csv(summary, usecols=["n"]).n.sum())
        if held != flown or counted != len(held):
            bad.append(f"{rel(export)}: {len(held)} episodes ({counted} in its summary), {rel(folder)} holds "
                       f"{len(flown)}: run `wfmon export {rel(folder)} -o {rel(export)}`")
    return bad


CITED_FIGURE = re.compile(r"results/[\w./=-]*?figures/[\w.=-]+\.(?:png|pdf)")


def stale_figures(pages: list[Path]) -> list[str]:
    """Figures the pages cite that are not what ``wfmon plot`` draws today: drawn before the folder's episodes
    changed, by other drawing code, or not drawn at all (``figures/plotted.json``, wfmon.analysis.report)."""
    import json

    from wfmon.analysis.report import MANIFEST, drawing_code_digest, episodes_digest

    bad, code = [], drawing_code_digest()
    cited = sorted({m for page in pages for m in CITED_FIGURE.findall(page.read_text())})
    for path in cited:
        figures = ROOT / path.rsplit("/figures/", 1)[0] / "figures"
        folder, rerun = figures.parent, f"run `wfmon plot {path.rsplit('/figures/', 1)[0]}`"
        manifest = figures / MANIFEST
        if not manifest.is_file():
            bad.append(f"{path}: {rel(figures)} has no {MANIFEST}: {rerun}")
            continue
        drawn = json.loads(manifest.read_text())
        pairs = pd.concat([pd.read_csv(p, usecols=["config_hash", "seed"]) for p in folder.rglob("episodes.csv")])
        if Path(path).name not in drawn["files"]:
            bad.append(f"{path}: not among the files wfmon plot drew: {rerun}")
        elif drawn["drawn_by"] != code:
            bad.append(f"{path}: drawn by other code than today's ({drawn['drawn_by']}, now {code}): {rerun}")
        elif drawn["episodes_digest"] != episodes_digest(pairs):
            bad.append(f"{path}: drawn from other episodes than {rel(folder)} holds: {rerun}")
    return bad


def test_cited_figures_are_what_wfmon_plot_draws_today():
    bad = stale_figures(PAGES)
    assert not bad, "stale figures:\n" + "\n".join(bad)


@pytest.mark.parametrize("page", PAGES, ids=rel)
def test_relative_links_exist(page):
    bad = bad_links(page)
    assert not bad, "broken links:\n" + "\n".join(bad)


@pytest.mark.parametrize("page", PAGES, ids=rel)
def test_named_python_files_and_modules_exist(page):
    bad = bad_code_names(page)
    assert not bad, "names of files or modules that do not exist:\n" + "\n".join(bad)


def test_the_checks_catch_what_they_should(tmp_path, monkeypatch):
    """A broken link, a missing file, a wrong anchor and a stale module name are each reported."""
    page = tmp_path / "page.md"
    page.write_text("# Title\n\n[ok](#title) [gone](missing.md) [anchor](#nowhere) ![img](no.png)\n\n"
                    "`wfmon/no_such.py` `tests/test_docs.py::test_not_there` `wfmon.harness.gather`\n\n"
                    "```bash\npython -c \"from wfmon.stats import no_such_name\"\n```\n", encoding="utf-8")
    monkeypatch.setattr(sys.modules[__name__], "rel", lambda p: p.name)
    links = "\n".join(bad_links(page))
    assert "[gone](missing.md)" in links and "#nowhere" in links and "no.png" in links and "#title" not in links
    names = "\n".join(bad_code_names(page))
    assert "wfmon/no_such.py" in names and "test_not_there" in names
    assert "wfmon.harness" in names and "no_such_name" in names


@pytest.mark.parametrize("page", PAGES, ids=rel)
def test_numbers_match_their_results_files(page):
    bad = bad_numbers(page)
    assert not bad, "numbers that their results files no longer hold:\n" + "\n".join(bad)


def test_exports_hold_their_folders_episodes():
    bad = stale_exports()
    assert not bad, "stale exports:\n" + "\n".join(bad)


def test_the_number_checks_catch_what_they_should(tmp_path, monkeypatch):
    """A number its file no longer holds, a missing file, a bad expression and a check with too few numbers are
    each reported, naming the page's line, the number and the file; numbers that match pass."""
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "bench.csv").write_text("benchmark,median,superseded\nfire_step,130.83,False\n"
                                                    "fire_step,99.0,True\nsweep,110573952.77,False\n")
    (tmp_path / "results" / "table.csv").write_text("samples,return_mean\n80000,629.1\n360000,4.1\n")
    (tmp_path / "sweeps").mkdir()
    (tmp_path / "sweeps" / "s.yaml").write_text("overrides: [seeds=100]\nsweeps:\n  - {controller: random}\n"
                                                "  - {controller: dqn, filter: \"ekf,pf\", "
                                                "penalty: \"off,low,high\"}\n")
    page = tmp_path / "page.md"
    page.write_text("| 131 us<!-- results/bench.csv: where(benchmark=\"fire_step\").median --> | 1,045 |\n"
                    "110.6 s<!-- results/bench.csv: where(benchmark=\"sweep\").median / 1e6 --> and "
                    "0.1<!-- : 0.14 ~ 0.05 -->\n"
                    "7<!-- sweeps/s.yaml: jobs --> x 100<!-- : seeds -->, 80k: 629, 360k: 4<!-- results/table.csv: "
                    "rows[[\"samples\", \"return_mean\"]] -->\n"
                    "130 us<!-- results/bench.csv: where(benchmark=\"fire_step\").median -->\n"
                    "99<!-- results/bench.csv: where(benchmark=\"fire_step\", superseded=True).median -->\n"
                    "8 jobs<!-- sweeps/s.yaml: jobs -->, 80k: 629, 360k: 5<!-- results/table.csv: "
                    "rows[[\"samples\", \"return_mean\"]] -->\n"
                    "5<!-- results/gone.csv: median -->, 5<!-- results/bench.csv: no_such_column -->, "
                    "<!-- results/bench.csv: 1 -->\n"
                    "```\n1<!-- results/bench.csv: 2 -->\n```\n", encoding="utf-8")
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    monkeypatch.setattr(sys.modules[__name__], "rel", lambda p: p.name)
    bad = bad_numbers(page)
    assert bad[0] == ("page.md:4: the page says 130, but results/bench.csv gives 130.83 "
                      "(where(benchmark=\"fire_step\").median)")
    assert bad[1] == "page.md:6: the page says 8, but sweeps/s.yaml gives 7 (jobs)"
    assert bad[2] == ("page.md:6: the page says 5, but results/table.csv gives 4.1 "
                      "(rows[[\"samples\", \"return_mean\"]])")
    assert bad[3].startswith("page.md:7: 5: no file 'results/gone.csv'") and "NameError" in bad[4]
    assert bad[5] == "page.md:7: 0 numbers before the check, but results/bench.csv gives 1 (1)"
    assert len(bad) == 6  # lines 1-3 and 5 match; the code block is not checked


ENV_EXAMPLE = re.compile(r"```python\n(from wfmon\.envs import parallel_env\n.*?)```\s*prints `([^`]+)`", re.S)


@cache
def printed(code: str) -> str:
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert run.returncode == 0, run.stderr
    return run.stdout.strip()


@pytest.mark.slow  # a whole episode in a process of its own, per page
@pytest.mark.parametrize("page", [ROOT / "README.md", ROOT / "docs" / "rl.md"], ids=rel)
def test_the_env_example_prints_what_the_page_says(page):
    """The PettingZoo example of README.md and docs/rl.md, run as written, prints the metrics the page gives."""
    pytest.importorskip("pettingzoo")
    example = ENV_EXAMPLE.search(page.read_text(encoding="utf-8"))
    assert example, f"{rel(page)}: no parallel_env example followed by what it prints"
    assert printed(example.group(1)) == example.group(2), f"{rel(page)} says it prints {example.group(2)}"


FIDELITY = ROOT / "results" / "paper" / "figures" / "fidelity.csv"
LARGE_FACTOR = 1.5


def large_deviations(fidelity: pd.DataFrame, factors: pd.DataFrame) -> tuple[str, set[tuple[str, str]]]:
    """The profile closest to the paper (the smallest "all four" factor of its "Fig. 3, all points" row in
    ``fidelity_factors.csv``) and its (point, metric) pairs further than :data:`LARGE_FACTOR` from the paper's."""
    closest = factors[factors.group == "Fig. 3, all points"].set_index("set")["all four"].idxmin()
    large = fidelity[(fidelity.set == closest) & (fidelity.factor > LARGE_FACTOR)]
    return str(closest).removeprefix("Profile "), {(r.point, r.name) for r in large.itertuples()}


def listed_deviations(text: str) -> tuple[str, set[tuple[str, str]]]:
    """reproducing.md's "What still differs": the profile it names closest, and its table's (point, metric) rows."""
    section = text.split("## What still differs from the paper, and why", 1)[1].split("\n## ", 1)[0]
    closest = re.search(r"closest to the paper is `(\w+)`", section)
    table = section[section.index("| point | metric |"):].split("\n\n", 1)[0]  # the first table: the list
    rows = re.findall(r"^\| ([^|]+?) \| (flown over|observed|PF map error|wind error) \|", table, re.M)
    return (closest.group(1) if closest else ""), {(point.strip(), metric) for point, metric in rows}


def test_what_still_differs_lists_every_large_deviation_of_the_closest_profile():
    profile, expected = large_deviations(pd.read_csv(FIDELITY), pd.read_csv(FIDELITY.with_name("fidelity_factors.csv")))
    named, listed = listed_deviations((ROOT / "docs" / "reproducing.md").read_text(encoding="utf-8"))
    assert named == profile, f"docs/reproducing.md names `{named}` closest; {FIDELITY.name} gives `{profile}`"
    assert listed == expected, (f"docs/reproducing.md 'What still differs' lists {sorted(listed - expected)} that are "
                                f"not over {LARGE_FACTOR} and misses {sorted(expected - listed)}")
