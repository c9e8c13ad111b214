"""What is true of the code as a whole: layers, public names, docstrings.

- Layers: every import in the package (at any depth, relative or absolute) goes to
  the same layer or a lower one: ``_version``, ``_validate``, ``_io``, ``units`` -> ``model`` ->
  ``estimation`` -> ``analysis`` -> ``experiments`` -> ``report`` -> ``config`` ->
  ``cli`` -> the package itself (``__init__``, ``__main__``).
- ``__all__``: every module has one; it lists names the module defines, and every
  public function or class the module defines.
- numpydoc: every public function, method and class documents exactly the
  parameters of its signature (after python-control's ``docstrings_test.py``).

Each checker is also run on a small synthetic module that breaks its rule, so that a
checker that can no longer fail is caught.
"""
from __future__ import annotations

import ast
import importlib
import inspect
import pkgutil
from pathlib import Path

import pytest

import errbudget

ROOT = Path(errbudget.__file__).resolve().parent
LAYERS = ["errbudget._version", "errbudget.errors", "errbudget._validate", "errbudget._io", "errbudget.units", "errbudget.runspec",
          "errbudget.model", "errbudget.estimation",
          "errbudget.analysis", "errbudget.experiments", "errbudget.report", "errbudget.workflows", "errbudget.config",
          "errbudget.sweeps", "errbudget.commands",
          "errbudget.cli",
          "errbudget"]


def layer_of(module):
    """Index of the layer of a module name of the package (the longest prefix in LAYERS)."""
    best = None
    for i, name in enumerate(LAYERS):
        if module == name or module.startswith(name + "."):
            if best is None or len(name) > len(LAYERS[best]):
                best = i
    return best


def _module_names():
    out = {}
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def imports_of(module, source, is_package=False):
    """Every errbudget module imported by ``source`` (the module ``module``), with line numbers."""
    tree = ast.parse(source)
    base = module.split(".") if is_package else module.split(".")[:-1]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(a.name, node.lineno) for a in node.names if a.name.split(".")[0] == "errbudget"]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                pkg = base[: len(base) - node.level + 1]
                target = ".".join(pkg + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "errbudget":
                continue
            for a in node.names:  # 'from pkg import sub' may name a submodule
                sub = f"{target}.{a.name}"
                found.append((sub if sub in MODULES else target, node.lineno))
    return found


MODULES = _module_names()


def layer_violations(module, source, is_package=False):
    """Imports of ``module`` that go to a higher layer: list of (target, line)."""
    own = layer_of(module)
    return [(t, line) for t, line in imports_of(module, source, is_package) if layer_of(t) > own]


def test_every_module_has_a_layer():
    for name in MODULES:
        assert layer_of(name) is not None, name


def test_imports_only_go_down():
    bad = []
    for name, path in MODULES.items():
        for target, line in layer_violations(name, path.read_text(), path.name == "__init__.py"):
            bad.append(f"{path.relative_to(ROOT.parent)}:{line}: {name} imports {target} "
                       f"(layer {LAYERS[layer_of(target)]} is above {LAYERS[layer_of(name)]})")
    assert not bad, "\n".join(bad)


def test_the_layer_check_catches_an_upward_import():
    src = "def f():\n    from ..analysis.simulation import simulate\n    import errbudget.cli\n"
    assert [t for t, _ in layer_violations("errbudget.model.sources", src)] == ["errbudget.analysis.simulation",
                                                                               "errbudget.cli"]
    assert layer_violations("errbudget.analysis.stability", "from .simulation import simulate\n") == []


# ----------------------------------------------------------------------------- __all__
def _public_modules():
    mods = []
    for info in pkgutil.walk_packages(errbudget.__path__, "errbudget."):
        if info.name.endswith("__main__"):
            continue
        mods.append(importlib.import_module(info.name))
    return mods


def all_problems(mod):
    """Problems with a module's ``__all__``: missing, names it does not define, public names it leaves out."""
    if not hasattr(mod, "__all__"):
        return [f"{mod.__name__}: no __all__"]
    out = [f"{mod.__name__}.__all__: {n!r} is not defined" for n in mod.__all__ if not hasattr(mod, n)]
    if len(set(mod.__all__)) != len(mod.__all__):
        out.append(f"{mod.__name__}.__all__ has duplicates")
    for n, obj in vars(mod).items():
        if n.startswith("_") or not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        if getattr(obj, "__module__", None) == mod.__name__ and n not in mod.__all__:
            out.append(f"{mod.__name__}: public {n!r} is not in __all__")
    return out


def test_every_module_all():
    problems = [p for mod in _public_modules() for p in all_problems(mod)]
    assert not problems, "\n".join(problems)


def test_package_names_resolve():
    for name in errbudget.__all__:
        assert getattr(errbudget, name) is not None, name
    with pytest.raises(AttributeError, match="no attribute"):
        errbudget.not_a_name  # noqa: B018


def test_the_all_check_catches_a_missing_name():
    import types

    m = types.ModuleType("errbudget_fake")
    exec("__all__ = ['f', 'g']\ndef f(): pass\ndef h(): pass\n", m.__dict__)
    for obj in (m.f, m.h):
        obj.__module__ = "errbudget_fake"
    probs = all_problems(m)
    assert any("'g' is not defined" in p for p in probs) and any("'h' is not in __all__" in p for p in probs)


# ----------------------------------------------------------------------------- numpydoc
def _documented(doc, section="Parameters"):
    from numpydoc.docscrape import NumpyDocString

    names = []
    for p in NumpyDocString(doc or "")[section]:
        for n in p.name.split(","):
            n = n.strip()
            if n:
                names.append(n)
    return names


def _signature_names(obj):
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return None
    out = []
    for p in sig.parameters.values():
        if p.name in ("self", "cls"):
            continue
        out.append({p.VAR_POSITIONAL: f"*{p.name}", p.VAR_KEYWORD: f"**{p.name}"}.get(p.kind, p.name))
    return out


def docstring_problems(name, obj, doc=None, fields=False):
    """Differences between a callable's signature and the Parameters its docstring lists.

    ``fields``: the callable is a dataclass's ``__init__``, whose fields may be documented
    as Attributes (numpydoc's section for the data of a class) instead of Parameters.
    """
    sig = _signature_names(obj)
    if sig is None:
        return []
    doc = inspect.getdoc(obj) if doc is None else doc
    if not doc:
        return [f"{name}: no docstring"]
    documented = [d.lstrip("*") for d in _documented(doc) + (_documented(doc, "Attributes") if fields else [])]
    expected = [s.lstrip("*") for s in sig]
    out = []
    for s in expected:
        if s not in documented:
            out.append(f"{name}: parameter {s!r} is not documented")
    for d in documented:
        if d not in expected:
            out.append(f"{name}: documents {d!r}, which is not a parameter")
    return out


def _public_callables():
    for mod in _public_modules():
        for n in getattr(mod, "__all__", []):
            obj = getattr(mod, n)
            if getattr(obj, "__module__", None) != mod.__name__:
                continue
            if inspect.isfunction(obj):
                yield f"{mod.__name__}.{n}", obj, None, False
            elif inspect.isclass(obj):
                init = obj.__init__ if "__init__" in vars(obj) or hasattr(obj, "__dataclass_fields__") else None
                if init is not None and init is not object.__init__:
                    yield f"{mod.__name__}.{n}", init, inspect.getdoc(obj), hasattr(obj, "__dataclass_fields__")
                for m, member in vars(obj).items():
                    if m.startswith("_"):
                        continue
                    if isinstance(member, (classmethod, staticmethod)):
                        member = member.__func__
                    if inspect.isfunction(member):
                        yield f"{mod.__name__}.{n}.{m}", member, None, False


def test_numpydoc_parameters_match_signatures():
    problems = [p for name, obj, doc, fields in _public_callables() for p in docstring_problems(name, obj, doc, fields)]
    assert not problems, f"{len(problems)} problems:\n" + "\n".join(problems)


def test_the_docstring_check_catches_a_mismatch():
    def f(a, b, *args, c=1, **kw):
        """Do.

        Parameters
        ----------
        a, b : float
        *args
        z : int
        """

    probs = docstring_problems("f", f)
    assert "f: parameter 'c' is not documented" in probs and "f: parameter 'kw' is not documented" in probs
    assert "f: documents 'z', which is not a parameter" in probs
    assert not any("'a'" in p or "'b'" in p or "'args'" in p for p in probs)


# ----------------------------------------------------------------------------- API traps
def test_no_module_is_shadowed_by_a_public_name():
    """``errbudget.budget`` and ``errbudget.simulate`` used to be both a module and the function that
    hid it (``import errbudget.simulate as s`` gave the function): in every package, the attribute
    named like a submodule is that submodule."""
    import sys

    clash = []
    for name in MODULES:
        if "." not in name or name.endswith("__main__"):
            continue
        importlib.import_module(name)
        parent, child = name.rsplit(".", 1)
        if getattr(sys.modules[parent], child, None) is not sys.modules[name]:
            clash.append(name)
    from errbudget import _MODULES, _NAMES

    clash += [n for n in _NAMES if f"errbudget.{n}" in MODULES or n in _MODULES]
    assert not clash, clash


def test_no_backend_switch_and_no_pyplot():
    """``paper._plt()`` used to call ``matplotlib.use('Agg')`` on every write (a notebook's backend
    switched); figures are ``matplotlib.figure.Figure`` objects with their own canvas."""
    bad = []
    for name, path in MODULES.items():
        if name == "errbudget.cli":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "use" \
                    and isinstance(node.func.value, ast.Name) and node.func.value.id == "matplotlib":
                bad.append(f"{name}:{node.lineno}: matplotlib.use")
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                mods = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
                names = [a.name for a in node.names] if isinstance(node, ast.ImportFrom) else []
                if any(m == "matplotlib.pyplot" for m in mods) or (mods == ["matplotlib"] and "pyplot" in names):
                    bad.append(f"{name}:{node.lineno}: pyplot")
    assert not bad, bad


def test_compiled_cache_is_bounded():
    """``budget._CACHE`` used to grow without bound over a sweep of geometries."""
    import numpy as np

    from errbudget.analysis import compiled

    rng = np.random.default_rng(0)
    for _ in range(compiled._COMPILED_MAX + 8):
        compiled.compiled_for(errbudget.Array.random_triads(rng))
    assert len(compiled._COMPILED) == compiled._COMPILED_MAX
