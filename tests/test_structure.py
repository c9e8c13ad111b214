"""What is true of the code as a whole: layers, public names, docstrings.

- Layers: every import in the package (at any depth, relative or absolute) goes to
  the same layer or a lower one: ``_version``, ``_validate``, ``_io``, ``units`` -> ``model`` ->
  ``estimation`` -> ``analysis`` -> ``experiments`` -> ``report`` -> ``config`` ->
  ``cli`` -> the package itself (``__init__``, ``__main__``).
- ``__all__``: every module has one; it lists names the module defines, and every
  public function or class the module defines.
- numpydoc: every public function, method and class documents exactly the
  parameters of its signature (after python-control's ``docstrings_test.py``).
- Size and coupling (issue 25): no module over 800 lines; no function over 80 code lines
  (numba kernels excepted, listed by name); no import cycle inside a layer; no import of
  another module's private names; no ``print`` or progress bar (tqdm) below ``experiments/``.
  Each is compared with a KNOWN list of today's violations, to be emptied.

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
          "errbudget.analysis", "errbudget.config", "errbudget.experiments", "errbudget.report", "errbudget.workflows",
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


# ----------------------------------------------------------------------------- size rules (issue 25)
# Each rule is a checker run on the whole package; the test asserts the violations found equal a
# KNOWN list, so that it fails both on a new violation and on an entry that no longer holds (a module
# split, a function shortened: delete its entry). Each checker is also run on a synthetic module.
MAX_MODULE_LINES = 800
MAX_FUNCTION_CODE_LINES = 80
NUMBA_DECORATORS = {"njit", "jit", "vectorize", "guvectorize"}
BELOW_EXPERIMENTS = LAYERS[: LAYERS.index("errbudget.experiments")]  # _version ... analysis


def _rel(name):
    return str(MODULES[name].relative_to(ROOT.parent)) if name in MODULES else name


def long_module(source, limit=MAX_MODULE_LINES):
    """Number of lines of ``source`` if it exceeds ``limit``, else None."""
    n = len(source.splitlines())
    return n if n > limit else None


def _decorator_name(node):
    """``njit`` for ``@njit``, ``@njit(...)``, ``@numba.njit(...)``, ``@nb.njit``."""
    if isinstance(node, ast.Call):
        node = node.func
    if isinstance(node, ast.Attribute):
        return node.attr
    if isinstance(node, ast.Name):
        return node.id
    return None


def is_numba_kernel(node):
    """Whether a ``def`` is decorated by numba's ``njit``/``jit``/``vectorize``/``guvectorize``."""
    return any(_decorator_name(d) in NUMBA_DECORATORS for d in node.decorator_list)


def _functions(tree):
    """Every ``def`` of a module (methods and nested functions included), with its dotted qualname."""
    out = []

    def visit(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                q = f"{prefix}{child.name}"
                out.append((q, child))
                visit(child, q + ".")
            elif isinstance(child, ast.ClassDef):
                visit(child, f"{prefix}{child.name}.")
            else:
                visit(child, prefix)

    visit(tree, "")
    return out


def code_lines(node, lines):
    """Lines of code of a function's body: non-blank, non-comment lines, the docstring excluded.

    Nested functions count in the function that holds them (and again on their own).
    """
    body = node.body
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
            and isinstance(body[0].value.value, str):
        body = body[1:]
    if not body:
        return 0
    start = min([body[0].lineno] + [d.lineno for d in getattr(body[0], "decorator_list", [])])
    end = max(s.end_lineno for s in body)
    text = lines[start - 1:end]
    return sum(1 for ln in text if ln.strip() and not ln.strip().startswith("#"))


def long_functions(source, limit=MAX_FUNCTION_CODE_LINES):
    """``{qualname: code lines}`` of the functions of ``source`` over ``limit``, and the numba
    kernels among them as a second dict."""
    tree, lines = ast.parse(source), source.splitlines()
    plain, kernels = {}, {}
    for q, node in _functions(tree):
        n = code_lines(node, lines)
        if n > limit:
            (kernels if is_numba_kernel(node) else plain)[q] = n
    return plain, kernels


def import_cycles(graph):
    """Strongly connected components of more than one module (or a module importing itself) of
    ``graph`` (``{module: set of modules}``), each as a sorted tuple; the list sorted (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def strong(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in graph.get(v, ()):
                out.append(tuple(sorted(comp)))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    return sorted(out)


def same_layer_graph(sources):
    """``{module: modules of its own layer it imports}`` (module-level and function-level imports),
    from ``{module: (source, is_package)}``."""
    graph = {}
    for name, (source, is_package) in sources.items():
        own = layer_of(name)
        graph[name] = {t for t, _ in imports_of(name, source, is_package)
                       if t != name and layer_of(t) == own and t in sources}
    return graph


def _private(name):
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def private_imports(module, source, is_package=False):
    """Private names (``_x``, not dunders) of another package module that ``source`` imports
    (``from .x import _y``) or reads from an imported module (``from . import x; x._y``):
    a list of (target module, name, line). A private *module* (``from . import _io``) is a
    module, not a private name, and importing its public names is allowed."""
    tree = ast.parse(source)
    base = module.split(".") if is_package else module.split(".")[:-1]
    found, aliases = [], {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                target = ".".join(base[: len(base) - node.level + 1] + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "errbudget":
                continue
            for a in node.names:
                sub = f"{target}.{a.name}"
                if sub in MODULES:  # a submodule: a module, not a name
                    aliases[a.asname or a.name] = sub
                elif _private(a.name) and target != module:
                    found.append((target, a.name, node.lineno))
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "errbudget" and a.asname:
                    aliases[a.asname] = a.name
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                and node.value.id in aliases and _private(node.attr) and aliases[node.value.id] != module:
            found.append((aliases[node.value.id], node.attr, node.lineno))
    return sorted(set(found), key=lambda f: (f[2], f[0], f[1]))


def prints_and_progress(source):
    """Calls of ``print`` and imports of ``tqdm`` in ``source``: a list of (kind, enclosing function
    qualname or '<module>', line)."""
    tree = ast.parse(source)
    where = {}
    for q, fn in sorted(_functions(tree), key=lambda f: f[0].count(".")):
        for sub in ast.walk(fn):
            where[id(sub)] = q  # deeper functions overwrite
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "print":
            found.append(("print", where.get(id(node), "<module>"), node.lineno))
        elif isinstance(node, ast.Import) and any(a.name.split(".")[0] == "tqdm" for a in node.names):
            found.append(("tqdm", where.get(id(node), "<module>"), node.lineno))
        elif isinstance(node, ast.ImportFrom) and not node.level and (node.module or "").split(".")[0] == "tqdm":
            found.append(("tqdm", where.get(id(node), "<module>"), node.lineno))
    return sorted(found, key=lambda f: f[2])


# The KNOWN lists: the violations of main at 4a16f9b, to be emptied by issue 25 (delete an entry
# when its module is split or its function shortened; never add one: an entry only moves, with the code
# it stands for).
KNOWN_LONG_MODULES = {}  # module: lines (only the names are compared)
KNOWN_LONG_FUNCTIONS = {}  # module:qualname: code lines at 4a16f9b (only the names are compared)
# Numba kernels over the limit, by function name (not module, so that moving one needs no edit):
# a kernel is one compiled loop, and splitting it costs a call per sample. This is the rule's one
# exception, and it is exact: a kernel shortened below the limit must leave the list.
NUMBA_KERNELS = {"run_chunk", "run_hybrid_chunk", "_omega_from_x"}
KNOWN_IMPORT_CYCLES = []  # each a strongly connected component of one layer's import graph
KNOWN_PRIVATE_IMPORTS = set()  # (importing module, module of the name, private name)
KNOWN_PRINTS_BELOW_EXPERIMENTS = set()  # (module, enclosing function, 'print' or 'tqdm')


def _compare(found, known, what, hint="fix them; the KNOWN lists only shrink"):
    """Assert ``found`` (set) equals ``known``: new violations and stale entries both fail."""
    new, stale = sorted(set(found) - set(known)), sorted(set(known) - set(found))
    msg = []
    if new:
        msg.append(f"{len(new)} new {what} ({hint}):\n" + "\n".join(map(str, new)))
    if stale:
        msg.append(f"{len(stale)} KNOWN {what} no longer found (delete the entries):\n" + "\n".join(map(str, stale)))
    assert not msg, "\n".join(msg)


def test_the_known_comparison_fails_on_new_and_on_stale_entries():
    _compare({"a", "b"}, {"b", "a"}, "things")
    with pytest.raises(AssertionError, match="1 new things"):
        _compare({"a", "b"}, {"a"}, "things")
    with pytest.raises(AssertionError, match="1 KNOWN things no longer found"):
        _compare({"a"}, {"a", "b"}, "things")


def test_no_module_over_800_lines():
    found = {}
    for name, path in MODULES.items():
        n = long_module(path.read_text())
        if n is not None:
            found[name] = n
    _compare(found, KNOWN_LONG_MODULES, f"modules over {MAX_MODULE_LINES} lines")


def test_the_module_size_check_catches_a_long_module():
    assert long_module("x = 1\n" * 801) == 801
    assert long_module("x = 1\n" * 800) is None


def test_no_function_over_80_code_lines():
    found, kernels = {}, {}
    for name, path in MODULES.items():
        plain, numba = long_functions(path.read_text())
        found.update({f"{name}:{q}": n for q, n in plain.items()})
        kernels.update({q.rsplit(".", 1)[-1]: f"{name}:{q}" for q in numba})
    _compare(found, KNOWN_LONG_FUNCTIONS, f"functions over {MAX_FUNCTION_CODE_LINES} code lines")
    _compare(set(kernels), NUMBA_KERNELS, f"numba kernels over {MAX_FUNCTION_CODE_LINES} code lines",
             hint="a kernel is one compiled loop: list it by name in NUMBA_KERNELS")


def test_the_function_size_check_catches_a_long_function():
    body = "".join(f"    x{i} = {i}\n" for i in range(81))
    padding = '    """Doc.\n\n    More doc.\n    """\n' + "    # a comment\n\n" * 30
    src = (f"def long():\n{padding}{body}"
           f"def short():\n{padding}{body.replace('    x80 = 80', '    # x80 = 80')}"
           f"class C:\n    def m(self):\n    {body.replace(chr(10) + '    ', chr(10) + '        ')}"
           f"@numba.njit(cache=True)\ndef kernel():\n{body}"
           f"@njit\ndef kernel2():\n{body}")
    plain, kernels = long_functions(src)
    assert plain == {"long": 81, "C.m": 81}
    assert kernels == {"kernel": 81, "kernel2": 81}
    # a nested function counts in the function that holds it, and on its own
    nested = "def outer():\n    def inner():\n" + body.replace("    ", "        ")
    assert long_functions(nested)[0] == {"outer": 82, "outer.inner": 81}


def test_no_import_cycle_inside_a_layer():
    sources = {name: (path.read_text(), path.name == "__init__.py") for name, path in MODULES.items()}
    graph = same_layer_graph(sources)
    cycles = import_cycles(graph)
    edges = {c: sorted(f"{a} -> {b}" for a in c for b in graph[a] if b in c) for c in cycles}
    new = [c for c in cycles if c not in KNOWN_IMPORT_CYCLES]
    stale = [c for c in KNOWN_IMPORT_CYCLES if c not in cycles]
    assert not new and not stale, (
        "new cycles (edges):\n" + "\n".join(f"{c}: {edges[c]}" for c in new)
        + "\nKNOWN cycles no longer found (delete the entries):\n" + "\n".join(map(str, stale)))


def test_the_cycle_check_catches_a_cycle():
    sources = {
        "errbudget.model.a": ("from .b import f\n", False),
        "errbudget.model.b": ("def f():\n    from errbudget.model import c\n", False),  # function-level
        "errbudget.model.c": ("from . import a\n", False),
        "errbudget.model.d": ("from .a import g\n", False),  # imports into the cycle, not part of it
        "errbudget.estimation.e": ("from ..model import a\n", False),  # other layer
    }
    saved = dict(MODULES)
    MODULES.update({n: Path(n) for n in sources})  # 'from . import a' resolves to a submodule
    try:
        graph = same_layer_graph(sources)
    finally:
        MODULES.clear()
        MODULES.update(saved)
    assert import_cycles(graph) == [("errbudget.model.a", "errbudget.model.b", "errbudget.model.c")]
    assert graph["errbudget.estimation.e"] == set()
    assert import_cycles({"x": {"y"}, "y": set()}) == []


def test_no_import_of_another_modules_private_names():
    found = {(name, target, n) for name, path in MODULES.items()
             for target, n, _ in private_imports(name, path.read_text(), path.name == "__init__.py")}
    _compare(found, KNOWN_PRIVATE_IMPORTS, "imports of another module's private names")


def test_the_private_import_check_catches_a_private_name():
    src = ("from .._io import atomic_write, _signals_held\n"
           "from .noise import RandomWalk, _check_dt as check\n"
           "from .. import _validate\nfrom . import sources\n"
           "from .._version import __version__\n"
           "import errbudget.model.geometry as geo\n"
           "def f():\n"
           "    from errbudget.model.readings import _private\n"
           "    return sources._cfg_number, _validate.as_float, geo._hidden, geo.Array\n")
    # a private module's public names are allowed; its private names are not
    assert private_imports("errbudget.model.gyro", src) == [
        ("errbudget._io", "_signals_held", 1), ("errbudget.model.noise", "_check_dt", 2),
        ("errbudget.model.readings", "_private", 8), ("errbudget.model.geometry", "_hidden", 9),
        ("errbudget.model.sources", "_cfg_number", 9)]


def test_no_print_or_progress_bar_below_experiments():
    found = {(name, where, kind) for name, path in MODULES.items()
             if layer_of(name) < LAYERS.index("errbudget.experiments")
             for kind, where, _ in prints_and_progress(path.read_text())}
    _compare(found, KNOWN_PRINTS_BELOW_EXPERIMENTS, "prints or progress bars below experiments/")


def test_the_print_check_catches_print_and_tqdm():
    src = ('"""Doc: >>> print(1)"""\n'
           "print('x')\n"
           "def f(progress):\n"
           "    from tqdm.auto import tqdm\n"
           "    def g():\n"
           "        print('y', file=None)\n"
           "    return obj.print('not the builtin')\n"
           "import tqdm\n")
    assert prints_and_progress(src) == [("print", "<module>", 2), ("tqdm", "f", 4), ("print", "f.g", 6),
                                        ("tqdm", "<module>", 8)]
    assert BELOW_EXPERIMENTS[-1] == "errbudget.config" and {"errbudget.units", "errbudget.analysis"} <= set(BELOW_EXPERIMENTS)
