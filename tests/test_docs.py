"""The documentation names only what exists: every relative link, every ``*.py`` path and every ``wfmon.*`` module.

Checked in README.md and every docs/*.md, without importing wfmon (module names are resolved by importlib's
path finder, attributes by reading the module's source):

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
import sys
import unicodedata
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

FENCE = re.compile(r"^(```|~~~)[^\n]*\n.*?^\1[ \t]*$", re.S | re.M)
INLINE = re.compile(r"(?<!`)`([^`]+)`(?!`)")
LINK = re.compile(r"!?\[((?:[^\[\]]|\[[^\]]*\])*)\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
PY_PATH = re.compile(r"(?<![\w./-])([\w][\w./-]*\.py)(?:::(\w+))?(?![\w])")
DOTTED = re.compile(r"wfmon(?:\.[A-Za-z_]\w*)*")
FROM_IMPORT = re.compile(r"\bfrom\s+(wfmon(?:\.\w+)*)\s+import\s+(\w+(?:\s+as\s+\w+)?(?:\s*,\s*\w+(?:\s+as\s+\w+)?)*)")
PLAIN_IMPORT = re.compile(r"(?:^|[;\s\"'])import\s+(wfmon(?:\.\w+)*)")
RUN_MODULE = re.compile(r"(?:^|\s)-m\s+(wfmon(?:\.\w+)*)")
EXTERNAL = ("http://", "https://", "mailto:", "ftp://")


def rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


def blank(match: re.Match) -> str:
    """The match's text as spaces, its newlines kept: positions in the page stay where they were."""
    return re.sub(r"[^\n]", " ", match.group(0))


def split_code(text: str) -> tuple[str, str, list[str], list[str]]:
    """The page without its code blocks, the same without its inline code too (both blanked in place, so
    positions are the page's), its fenced code blocks and its inline code spans."""
    blocks = [m.group(0) for m in FENCE.finditer(text)]
    outside_blocks = FENCE.sub(blank, text)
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
