"""Every public function and class of the package has a numpydoc docstring with a runnable
example, and a Parameters section where it takes more than one argument; every public method
has a docstring.  (The examples themselves run in ``tests/test_doctests.py``.)

"Public" means: defined in a module whose dotted path has no ``_``-prefixed part (the leaf
helpers ``_validation``, ``_format``, ``_c99`` excepted: they are the shared helpers), not
starting with ``_``, and listed in the module's ``__all__`` when it has one.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import needs
import pytest

import orthodiff

LEAVES = {"orthodiff._validation", "orthodiff._format", "orthodiff._c99"}
# deprecated shims kept for one release: documented by their pointer to the new home
SHIMS = {"orthodiff.streaming", "orthodiff.autotuning"}


def _modules():
    names = ["orthodiff"]
    for info in pkgutil.walk_packages(orthodiff.__path__, "orthodiff."):
        parts = info.name.split(".")[1:]
        if any(p.startswith("_") for p in parts) and info.name not in LEAVES:
            continue
        names.append(info.name)
    return sorted(names)


def _public(mod):
    names = getattr(mod, "__all__", None)
    for name, obj in vars(mod).items():
        if name.startswith("_") or (names is not None and name not in names):
            continue
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        if getattr(obj, "__module__", None) != mod.__name__:
            continue
        yield name, obj


def _n_params(obj) -> int:
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return 0
    return sum(1 for p in sig.parameters.values() if p.name not in ("self", "cls"))


def _problems(mod):
    out = []
    for name, obj in _public(mod):
        doc = inspect.getdoc(obj) or ""
        where = f"{mod.__name__}.{name}"
        if not doc:
            out.append(f"{where}: no docstring")
            continue
        if ">>>" not in doc:
            out.append(f"{where}: no example")
        is_exc = inspect.isclass(obj) and issubclass(obj, BaseException)
        is_protocol = inspect.isclass(obj) and getattr(obj, "_is_protocol", False)
        if not (is_exc or is_protocol) and _n_params(obj) > 1 and not (
                "Parameters\n" in doc or "Attributes\n" in doc):
            out.append(f"{where}: no Parameters section")
        if inspect.isclass(obj) and not is_exc:
            for mname, m in vars(obj).items():
                if mname.startswith("_"):
                    continue
                f = m.fget if isinstance(m, property) else getattr(m, "__func__", m)
                if not (inspect.isfunction(f)):
                    continue
                if not inspect.getdoc(getattr(obj, mname, None)) and not (f.__doc__ or ""):
                    out.append(f"{where}.{mname}: no docstring")
    return out


MODULES = [m for m in _modules() if m not in SHIMS]


def test_discovery_sees_the_package():
    assert {"orthodiff.families.jacobi", "orthodiff.discrete.fir", "orthodiff.spectra",
            "orthodiff.export"} <= set(MODULES)


@pytest.mark.parametrize("name", MODULES)
def test_public_names_are_documented_with_an_example(name):
    try:
        mod = importlib.import_module(name)
    except ModuleNotFoundError as exc:  # an optional extra that is not installed
        needs.missing(f"module {exc.name!r} (for {name})", "pip install '.[test]'")
    assert _problems(mod) == []
