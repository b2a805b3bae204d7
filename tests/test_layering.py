"""The import rules of the package, read from the source with ``ast`` (no import is executed).

The layers, from the bottom::

    leaf helpers   orthodiff._validation, orthodiff._format, orthodiff._c99
    families       orthodiff.families.*       (the continuous designs; each owns its spectra)
    discrete       orthodiff.discrete.*, orthodiff.spectra   (realisations, analysis)
    front door     orthodiff.export           (from_json / to_c by type registry)
    applications   detection, estimation, tuning, autotuning, adaptive, api, io, plotting,
                   examples, metrics, streaming, designer, batch
    command line   orthodiff.cli.*            (the only home of argparse)

Rules:

1. ``families`` import only leaf helpers and each other; a family reaches a realisation only
   through its convenience methods (``discretize``, ``to_iir``, ``state_variable_filter``,
   ``to_recursive``), imported inside the method.
2. ``discrete`` and ``spectra`` never import ``export``, an application or the CLI.
3. Nothing below the front door imports ``export``.
4. No module takes a private (``_``-prefixed) name or module from another package; within a
   package, siblings may share private helpers.  The leaf helpers are the shared modules:
   their public names may be imported from anywhere.
5. Module-level imports form no cycle (the convenience methods' local imports are the only
   way back up, and they run only when called).
6. Only ``orthodiff.cli`` imports argparse.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

import pytest

import orthodiff

ROOT = Path(orthodiff.__file__).parent
LEAVES = {"orthodiff._validation", "orthodiff._format", "orthodiff._c99"}
APPLICATIONS = ("orthodiff.detection", "orthodiff.estimation", "orthodiff.tuning",
                "orthodiff.autotuning", "orthodiff.adaptive", "orthodiff.api", "orthodiff.io",
                "orthodiff.plotting", "orthodiff.examples", "orthodiff.metrics",
                "orthodiff.cli", "orthodiff.streaming", "orthodiff.designer", "orthodiff.batch")
CONVENIENCE = {
    ("discretize", "orthodiff.discrete.fir", "design_fir"),
    ("to_iir", "orthodiff.discrete.iir", "design_iir"),
    ("state_variable_filter", "orthodiff.discrete.svf", "design_svf"),
    ("to_recursive", "orthodiff.discrete.recursive", "design_recursive"),
    ("estimate", "orthodiff.discrete.irregular", "estimate"),
}


def _modname(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _package(mod: str, path: Path) -> str:
    return mod if path.name == "__init__.py" else mod.rpartition(".")[0]


def _within(mod: str, prefix: str) -> bool:
    return mod == prefix or mod.startswith(prefix + ".")


class _Imports(ast.NodeVisitor):
    def __init__(self, mod: str, pkg: str):
        self.mod, self.pkg = mod, pkg
        self.func: list[str] = []
        self.type_checking = 0
        self.found: list[tuple[str, str | None, bool, str | None, int]] = []

    def visit_FunctionDef(self, node):
        self.func.append(node.name)
        self.generic_visit(node)
        self.func.pop()

    visit_AsyncFunctionDef = visit_FunctionDef

    def visit_If(self, node):
        test = node.test
        tc = (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
            isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")
        if tc:
            self.type_checking += 1
            for n in node.body:
                self.visit(n)
            self.type_checking -= 1
            for n in node.orelse:
                self.visit(n)
        else:
            self.generic_visit(node)

    def _add(self, target, name, lineno):
        if self.type_checking:
            return
        self.found.append((target, name, bool(self.func), self.func[0] if self.func else None,
                           lineno))

    def visit_Import(self, node):
        for a in node.names:
            self._add(a.name, None, node.lineno)

    def visit_ImportFrom(self, node):
        if node.level:
            base = self.pkg.split(".")
            if node.level > 1:
                base = base[: -(node.level - 1)]
            target = ".".join(base + ([node.module] if node.module else []))
        else:
            target = node.module or ""
        for a in node.names:
            sub = f"{target}.{a.name}"
            # "from . import x" names a module when x is one
            if (ROOT.parent / Path(*sub.split("."))).with_suffix(".py").exists() or (
                    ROOT.parent / Path(*sub.split(".")) / "__init__.py").exists():
                self._add(sub, None, node.lineno)
            else:
                self._add(target, a.name, node.lineno)


def _scan():
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        mod = _modname(path)
        v = _Imports(mod, _package(mod, path))
        v.visit(ast.parse(path.read_text(), str(path)))
        out[mod] = (path, [f for f in v.found if f[0].startswith("orthodiff") or
                           f[0] == "argparse"])
    return out


SCAN = _scan()


def _violations(rule):
    bad = []
    for mod, (path, found) in SCAN.items():
        for target, name, local, func, line in found:
            msg = rule(mod, target, name, local, func)
            if msg:
                bad.append(f"{path.relative_to(ROOT.parent)}:{line}: {mod} -> {target}"
                           f"{'.' + name if name else ''}: {msg}")
    return bad


def test_the_scan_sees_the_package():
    assert {"orthodiff.families.base", "orthodiff.discrete.fir", "orthodiff.export",
            "orthodiff.spectra", "orthodiff._format"} <= set(SCAN)
    fir_imports = {t for t, *_ in SCAN["orthodiff.discrete.fir"][1]}
    assert "orthodiff._format" in fir_imports and "orthodiff.discrete.base" in fir_imports


def test_families_import_only_leaves_and_each_other():
    def rule(mod, target, name, local, func):
        if not _within(mod, "orthodiff.families") or target == "argparse":
            return None
        if target in LEAVES or _within(target, "orthodiff.families"):
            return None
        if local and (func, target, name) in CONVENIENCE:
            return None
        return "a family may reach a realisation only through its convenience methods"

    assert _violations(rule) == []


def test_discrete_and_spectra_stay_below_the_front_door_and_applications():
    def rule(mod, target, name, local, func):
        if not (_within(mod, "orthodiff.discrete") or mod == "orthodiff.spectra"):
            return None
        if _within(target, "orthodiff.export") or any(_within(target, a) for a in APPLICATIONS):
            return "the core never imports the front door, an application or the CLI"
        return None

    assert _violations(rule) == []


def test_nothing_below_the_front_door_imports_it():
    core = ("orthodiff.families", "orthodiff.discrete", "orthodiff.spectra", *LEAVES)

    def rule(mod, target, name, local, func):
        if any(_within(mod, c) for c in core) and _within(target, "orthodiff.export"):
            return "export is the front door; nothing in the core imports it"
        return None

    assert _violations(rule) == []


def _area(mod: str) -> str:
    """The top-level package a module belongs to (``orthodiff.detection`` for
    ``orthodiff.detection.bearing.model``), or the module itself for a top-level module."""
    parts = mod.split(".")
    if len(parts) < 2:
        return mod
    top = ".".join(parts[:2])
    return top if (ROOT / parts[1] / "__init__.py").exists() else mod


def test_no_private_names_across_packages():
    def rule(mod, target, name, local, func):
        if target == "argparse" or _area(mod) == _area(target):
            return None
        if target not in LEAVES and any(p.startswith("_") and p != "__init__"
                                        for p in target.split(".")[1:]):
            return "private module of another package"
        if name and name.startswith("_") and not (name.startswith("__") and
                                                  name.endswith("__")):
            return "private name of another package"  # dunders (__version__) are public
        return None

    assert _violations(rule) == []


def test_module_level_imports_have_no_cycle():
    graph = defaultdict(set)
    for mod, (_, found) in SCAN.items():
        for target, _name, local, _func, _line in found:
            if not local and target in SCAN and target != mod:
                graph[mod].add(target)
    # a package's __init__ importing its own submodules is how packages work: drop the edge
    # from a submodule back to its own package __init__ (that import resolves to a sibling)
    for mod in list(graph):
        graph[mod] = {t for t in graph[mod] if not (mod.startswith(t + ".") and
                                                     SCAN[t][0].name == "__init__.py")}
    state: dict[str, int] = {}
    cycle: list[str] = []

    def visit(m, stack):
        state[m] = 1
        for t in sorted(graph[m]):
            if state.get(t) == 1:
                cycle.extend(stack[stack.index(t):] + [t] if t in stack else [m, t])
                return True
            if state.get(t) is None and visit(t, stack + [t]):
                return True
        state[m] = 2
        return False

    for m in sorted(SCAN):
        if state.get(m) is None and visit(m, [m]):
            break
    assert cycle == []


def test_leaf_helpers_import_only_leaf_helpers():
    def rule(mod, target, name, local, func):
        if mod in LEAVES and target != "argparse" and target not in LEAVES:
            return "a leaf helper is a leaf: it imports no other orthodiff module"
        return None

    assert _violations(rule) == []


def test_nothing_imports_the_command_line():
    def rule(mod, target, name, local, func):
        # orthodiff (lazily) and orthodiff.__main__ (``python -m orthodiff``) are entry points
        if _within(target, "orthodiff.cli") and not _within(mod, "orthodiff.cli") and \
                mod not in ("orthodiff", "orthodiff.__main__"):
            return "the command line is the top layer; nothing below imports it"
        return None

    assert _violations(rule) == []


def test_only_the_cli_package_uses_argparse():
    def rule(mod, target, name, local, func):
        if target == "argparse" and not _within(mod, "orthodiff.cli"):
            return "the command line lives in orthodiff.cli only"
        return None

    assert _violations(rule) == []


@pytest.mark.parametrize("example", [
    ("orthodiff.families.jacobi", "orthodiff.spectra", "x", False, None),
    ("orthodiff.discrete.fir", "orthodiff.export", "fir_to_c", True, "to_c"),
])
def test_the_rules_catch_a_violation(example):
    """A test that cannot fail is a defect: feed the rules a known violation."""
    mod, target, name, local, func = example
    saved = SCAN[mod]
    SCAN[mod] = (saved[0], saved[1] + [(target, name, local, func, 1)])
    try:
        with pytest.raises(AssertionError):
            test_families_import_only_leaves_and_each_other()
            test_discrete_and_spectra_stay_below_the_front_door_and_applications()
    finally:
        SCAN[mod] = saved
