"""The package's layers: imports point down only, and the simulation core loads no heavy library."""

from __future__ import annotations

import ast
import importlib
import importlib.util
import subprocess
import sys
from pathlib import Path

import wfmon

PACKAGE = Path(wfmon.__file__).parent

LAYERS = [
    {"wfmon", "wfmon.errors", "wfmon.files", "wfmon.bounds", "wfmon.runtime", "wfmon.seeding", "wfmon.stats",
     "wfmon.resolve", "wfmon.paths", "wfmon.palette"},
    {"wfmon.sim"},
    {"wfmon.belief"},
    {"wfmon.task"},
    {"wfmon.control"},
    {"wfmon.learn"},
    {"wfmon.store"},
    {"wfmon.compose"},
    {"wfmon.jobs"},
    {"wfmon.analysis"},
    {"wfmon.envs"},
    {"wfmon.app"},
    {"wfmon.bench"},
    {"wfmon.cli"},
]
"""From the bottom up: a module may import its own layer and those below it, never one above."""

CORE = ["wfmon.sim.fire", "wfmon.sim.aircraft", "wfmon.sim.camera", "wfmon.sim.world", "wfmon.belief",
        "wfmon.task.reward", "wfmon.task.metrics", "wfmon.task.episode", "wfmon.control.features"]
HEAVY = ("torch", "hydra", "omegaconf", "matplotlib", "pandas")


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def layer_of(module: str) -> int:
    for depth in range(module.count(".") + 1, 0, -1):
        prefix = ".".join(module.split(".")[:depth])
        for i, members in enumerate(LAYERS):
            if prefix in members:
                return i
    raise AssertionError(f"{module} is in no layer of tests/test_architecture.py")


def wfmon_imports(path: Path, runtime_only: bool = False) -> list[tuple[int, str]]:
    """Every wfmon module the file imports, at the top or inside a function, with its line (``runtime_only``:
    not those under ``if TYPE_CHECKING:``, which only a type checker runs)."""
    found = []
    tree = ast.parse(path.read_text())
    if runtime_only:
        for node in ast.walk(tree):
            if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
                node.body = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names if a.name.split(".")[0] == "wfmon"]
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "wfmon":
            found += [(node.lineno, f"{node.module}.{a.name}") for a in node.names]
    return found


def resolves(target: str) -> bool:
    """``target`` is a wfmon module, or a module and one name in it."""
    try:
        if importlib.util.find_spec(target) is not None:
            return True
    except ModuleNotFoundError:  # a name in a module, not a module
        pass
    parent, _, name = target.rpartition(".")
    try:
        return importlib.util.find_spec(parent) is not None and hasattr(importlib.import_module(parent), name)
    except ModuleNotFoundError:
        return False


def test_imports_point_down_the_layers_and_name_what_exists():
    up, missing = [], []
    for path in sorted(PACKAGE.rglob("*.py")):
        me = module_name(path)
        tree = ast.parse(path.read_text())
        assert not any(isinstance(n, ast.ImportFrom) and n.level for n in ast.walk(tree)), f"{path}: a relative import"
        for line, target in wfmon_imports(path):
            where = f"{path.relative_to(PACKAGE.parent)}:{line} imports {target}"
            if not resolves(target):
                missing.append(where)
            elif layer_of(target) > layer_of(me):
                up.append(where)
    assert not missing, "imports of what does not exist (function-local ones too):\n" + "\n".join(missing)
    assert not up, "imports up the layers:\n" + "\n".join(up)


def test_every_module_is_in_a_layer():
    for path in PACKAGE.rglob("*.py"):
        layer_of(module_name(path))


def test_the_simulation_core_loads_no_heavy_library():
    """Importing the world, the filters, the reward, the metrics and the episode loop loads none of torch,
    hydra, matplotlib or pandas (a fresh interpreter: this one has them all)."""
    code = (f"import sys; import {', '.join(CORE)}; "
            f"print(' '.join(m for m in {HEAVY!r} if m in sys.modules))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert loaded == []


def test_a_config_and_the_objects_it_builds_load_without_torch_or_matplotlib():
    """A config, and what it builds for any controller but the DQN (an evaluation worker's whole job)."""
    code = ("import sys; from wfmon.compose.config import load_config; "
            "import wfmon.compose.build, wfmon.jobs.evaluate; load_config(['controller=dqn']); "
            "print(' '.join(m for m in ('torch', 'matplotlib') if m in sys.modules))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert loaded == []


def _module_of(target: str) -> str:
    """The module an import names (``wfmon.a.b.name`` -> ``wfmon.a.b`` when ``name`` is not a module)."""
    try:
        if importlib.util.find_spec(target) is not None:
            return target
    except ModuleNotFoundError:
        pass
    return target.rpartition(".")[0]


def test_no_import_cycle_between_modules_counting_function_local_imports():
    """A package's ``__init__`` re-exporting its own modules is not a cycle; any other loop is."""
    graph: dict[str, set[str]] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        me = module_name(path)
        targets = {_module_of(t) for _, t in wfmon_imports(path, runtime_only=True)}
        graph[me] = {t for t in targets if t != me and not me.startswith(t + ".") and not t.startswith(me + ".")}
    cycles, state = [], {}

    def visit(node: str, stack: list[str]) -> None:
        state[node] = "open"
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == "open":
                cycles.append(" -> ".join(stack[stack.index(nxt):] + [nxt]))
            elif nxt not in state:
                visit(nxt, [*stack, nxt])
        state[node] = "done"

    for module in sorted(graph):
        if module not in state:
            visit(module, [module])
    assert not cycles, "import cycles:\n" + "\n".join(cycles)


OWN_KIND_MODULES = {"wfmon.control": "ControllerKind", "wfmon.belief": "FilterKind"}
"""Where each kind enum is defined: the only module that may switch on it."""


def _kind_tests(tree: ast.AST, enums: set[str]) -> list[int]:
    """Lines comparing with a member of one of ``enums``, or a ``.kind`` with a string."""

    def is_member(node: ast.AST) -> bool:
        return isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in enums

    def is_kind(node: ast.AST) -> bool:
        if isinstance(node, ast.Call) and node.args:  # str(cfg.controller.kind)
            node = node.args[0]
        return isinstance(node, ast.Attribute) and node.attr == "kind"

    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Compare):
            sides = [node.left, *node.comparators]
            if any(is_member(s) for s in sides) or (any(is_kind(s) for s in sides)
                                                    and any(isinstance(s, ast.Constant) for s in sides)):
                lines.append(node.lineno)
        elif isinstance(node, ast.Dict) and any(is_member(k) for k in node.keys if k is not None):
            lines.append(node.lineno)  # a dispatch table keyed by kind
    return lines


def test_no_switch_on_a_controller_or_filter_kind_outside_its_own_module():
    """A built-in is built from its target like a plug-in; what depends on its kind asks its own module."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        me = module_name(path)
        enums = {e for module, e in OWN_KIND_MODULES.items() if me != module}
        lines = _kind_tests(ast.parse(path.read_text()), enums)
        found += [f"{path.relative_to(PACKAGE.parent)}:{line}" for line in lines]
    assert not found, "a kind tested outside its module:\n" + "\n".join(found)


def test_the_kind_test_sees_a_switch():
    tree = ast.parse("if cfg.filter.kind == FilterKind.pf:\n    pass\nok = str(c.kind) == 'dqn'\n"
                     "t = {ControllerKind.dqn: 1}\nfine = p.kind == p.VAR_KEYWORD\n")
    assert _kind_tests(tree, {"FilterKind", "ControllerKind"}) == [1, 3, 4]


def test_the_readme_tree_names_every_layer_and_module():
    """The README's tree mirrors the layers above: each package and each module file in it."""
    readme = (PACKAGE.parent / "README.md").read_text()
    tree = readme[readme.index("```text\nwfmon/"):]
    tree = tree[:tree.index("```", 8)]
    missing = [f"{p.relative_to(PACKAGE.parent)}" for p in sorted(PACKAGE.rglob("*.py"))
               if p.name != "__init__.py" and "conf" not in p.parts and not (
                   p.name in tree and (p.parent == PACKAGE or f"{p.parent.name}/" in tree))]
    assert not missing, "modules the README's tree does not name:\n" + "\n".join(missing)
    layers = {m.split(".")[1] for layer in LAYERS for m in layer if m.count(".") == 1}
    assert all(f"{name}/" in tree for name in layers if (PACKAGE / name).is_dir())
