"""The on-disk cache of compiled CasADi functions is private (issue 9, defect 2).

``casadi.external`` loads a shared object from the cache, i.e. runs its code: a
directory or an entry planted by someone else must never be used. Each test plants
something in a temporary ``$ERRBUDGET_CACHE_DIR`` and checks that it is refused with a
warning, that the planted target receives no file, and that nothing is loaded from it.
The tests that change owners need root (chown to uid 65534); they are skipped otherwise.
"""
import hashlib
import os
import shutil
import subprocess
import warnings

import pytest

from errbudget._version import __version__
from errbudget.analysis import compiled

ca = pytest.importorskip("casadi")

NAME = "eb_cache_test"
KEY = b"test|cache-security"
HAVE_CC = shutil.which(os.environ.get("CC", "cc")) is not None
ROOT = hasattr(os, "getuid") and os.getuid() == 0
NOBODY = 65534


def entries(d):
    """The two entries of the test function in ``d`` (shared object, serialised form), named as the cache names
    them: the function's name and a digest of its key with the code's hash."""
    digest = hashlib.sha256(KEY + compiled._code_hash().encode()).hexdigest()[:32]
    return d / f"{NAME}-{digest}.so", d / f"{NAME}-{digest}.casadi"


def good():
    x = ca.SX.sym("x")
    return ca.Function(NAME, [x], [2 * x], ["x"], ["y"])


def evil():
    """What an attacker would plant: a function of the same name that computes something else."""
    x = ca.SX.sym("x")
    return ca.Function(NAME, [x], [x + 666], ["x"], ["y"])


def value(fun):
    return float(fun(3.0))


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A fresh cache location: ``base`` ($ERRBUDGET_CACHE_DIR, not created) and ``d`` (the versioned directory),
    and an attacker's directory ``evil`` (world-writable, as /tmp would be)."""
    base = tmp_path / "base"
    monkeypatch.setenv("ERRBUDGET_CACHE_DIR", str(base))
    d = base / f"casadi-{__version__}"
    bad = tmp_path / "evil"
    bad.mkdir()
    os.chmod(bad, 0o777)
    return base, d, bad


def built():
    """A build() that records its calls."""
    calls = []

    def build():
        calls.append(1)
        return good()

    return build, calls


def plant(kind, path):
    """An evil entry at ``path``: a shared object (needs a C compiler) or CasADi's serialised form."""
    fun = evil()
    if kind == "casadi":
        fun.save(str(path))
        return
    cg = ca.CodeGenerator(NAME, {"with_header": False})
    cg.add(fun)
    src = path.with_suffix(".c")
    src.write_text(cg.dump())
    subprocess.run([os.environ.get("CC", "cc"), "-O0", "-shared", "-fPIC", "-o", str(path), str(src)], check=True)
    src.unlink()
    assert value(ca.external(NAME, str(path))) == 669.0  # it would load, and compute something else


def assert_refused(record, what):
    msgs = [str(w.message) for w in record if "errbudget" in str(w.message)]
    assert msgs and any(what in m for m in msgs), msgs


# ----------------------------------------------------------------- the directory itself
def test_created_private(cache):
    base, d, _ = cache
    assert compiled.cache_dir() == d
    for p in (base, d):
        st = os.lstat(p)
        assert st.st_mode & 0o777 == 0o700 and st.st_uid == os.getuid()
    build, calls = built()
    assert value(compiled.cached_function(KEY, NAME, build)) == 6.0
    assert value(compiled.cached_function(KEY, NAME, build)) == 6.0
    assert len(calls) == 1  # the second call loaded the stored entry


def test_symlink_at_the_cache_directory_is_refused(cache):
    base, d, bad = cache
    base.mkdir(mode=0o700)
    os.symlink(bad, d)
    with pytest.warns(UserWarning) as record:
        assert compiled.cache_dir() is None
    build, calls = built()
    with pytest.warns(UserWarning, match="not caching"):
        fun = compiled.cached_function(KEY, NAME, build)
    assert value(fun) == 6.0 and calls == [1]
    assert os.listdir(bad) == []  # the link's target received nothing
    assert_refused(record, "is a symbolic link")


def test_symlink_at_the_parent_is_refused_before_anything_is_created(cache):
    """The parent used to be created through the link (mkdir(parents=True)): the target received the
    casadi-<version> directory before the check refused it."""
    base, d, bad = cache
    os.symlink(bad, base)
    with pytest.warns(UserWarning) as record:
        assert compiled.cache_dir() is None
    assert os.listdir(bad) == []
    with pytest.warns(UserWarning, match="not caching"):
        assert value(compiled.cached_function(KEY, NAME, good)) == 6.0
    assert os.listdir(bad) == []
    assert_refused(record, "is a symbolic link")


def assert_dir_refused(d, reason):
    """cache_dir() refuses (None, a warning giving ``reason``), the function is built uncached, ``d`` stays empty."""
    with pytest.warns(UserWarning) as record:
        assert compiled.cache_dir() is None
    with pytest.warns(UserWarning, match="not caching"):
        assert value(compiled.cached_function(KEY, NAME, good)) == 6.0
    assert os.listdir(d) == []
    assert_refused(record, reason)


@pytest.mark.parametrize("where", ["dir", "parent"])
@pytest.mark.parametrize("mode", [0o770, 0o707, 0o777])
def test_writable_by_others_is_refused(cache, where, mode):
    base, d, bad = cache
    base.mkdir(mode=0o700)
    d.mkdir(mode=0o700)
    os.chmod(d if where == "dir" else base, mode)
    assert_dir_refused(d, "writable by")


@pytest.mark.skipif(not ROOT, reason="needs root to chown to another user")
@pytest.mark.parametrize("where", ["dir", "parent"])
def test_owned_by_another_user_is_refused(cache, where):
    base, d, bad = cache
    base.mkdir(mode=0o700)
    d.mkdir(mode=0o700)
    os.chown(d if where == "dir" else base, NOBODY, NOBODY)
    assert_dir_refused(d, "owned by uid 65534")


# ----------------------------------------------------------------- checked before every use
@pytest.mark.skipif(not HAVE_CC, reason="needs a C compiler")
def test_directory_swapped_for_a_link_during_the_build_is_refused_at_the_store(cache):
    """The build (and the C compiler) can take seconds after cache_dir() checked the directory: the
    store checks it again, so a directory swapped for a link meanwhile receives nothing."""
    base, d, bad = cache
    assert compiled.cache_dir() == d

    def build():
        os.rename(d, base / "moved")
        os.symlink(bad, d)
        return good()

    with pytest.warns(UserWarning) as record:
        fun = compiled.cached_function(KEY, NAME, build)
    assert_refused(record, "symbolic link")
    assert value(fun) == 6.0
    assert os.listdir(bad) == []


@pytest.mark.parametrize("kind", ["so", "casadi"])
def test_directory_swapped_for_a_link_between_calls_is_never_loaded(cache, kind):
    if kind == "so" and not HAVE_CC:
        pytest.skip("needs a C compiler")
    base, d, bad = cache
    build, calls = built()
    compiled.cached_function(KEY, NAME, build)
    so, ser = entries(d)
    os.rename(d, base / "moved")
    os.symlink(bad, d)
    plant(kind, bad / (so if kind == "so" else ser).name)
    planted = sorted(os.listdir(bad))
    with pytest.warns(UserWarning) as record:
        fun = compiled.cached_function(KEY, NAME, build)
    assert value(fun) == 6.0 and len(calls) == 2
    assert sorted(os.listdir(bad)) == planted
    assert_refused(record, "is a symbolic link")


# ----------------------------------------------------------------- the entries
@pytest.mark.parametrize("kind", ["so", "casadi"])
def test_planted_symlink_entry_is_not_loaded(cache, kind):
    """A link in place of an entry (to a shared object elsewhere) was loaded: so.exists() follows it."""
    if kind == "so" and not HAVE_CC:
        pytest.skip("needs a C compiler")
    base, d, bad = cache
    assert compiled.cache_dir() == d
    so, ser = entries(d)
    entry = so if kind == "so" else ser
    target = bad / entry.name
    plant(kind, target)
    before = target.read_bytes()
    os.symlink(target, entry)
    build, calls = built()
    with pytest.warns(UserWarning, match="not loading the cached"):
        fun = compiled.cached_function(KEY, NAME, build)
    assert value(fun) == 6.0 and calls == [1]
    assert target.read_bytes() == before and sorted(os.listdir(bad)) == [entry.name]


@pytest.mark.skipif(not ROOT, reason="needs root to chown to another user")
@pytest.mark.parametrize("kind", ["so", "casadi"])
def test_entry_owned_by_another_user_is_not_loaded(cache, kind):
    if kind == "so" and not HAVE_CC:
        pytest.skip("needs a C compiler")
    base, d, bad = cache
    assert compiled.cache_dir() == d
    so, ser = entries(d)
    entry = so if kind == "so" else ser
    plant(kind, entry)
    os.chown(entry, NOBODY, NOBODY)
    with pytest.warns(UserWarning, match="owned by uid 65534"):
        assert value(compiled.cached_function(KEY, NAME, good)) == 6.0


@pytest.mark.parametrize("kind", ["so", "casadi"])
def test_entry_writable_by_others_is_not_loaded(cache, kind):
    if kind == "so" and not HAVE_CC:
        pytest.skip("needs a C compiler")
    base, d, bad = cache
    assert compiled.cache_dir() == d
    so, ser = entries(d)
    entry = so if kind == "so" else ser
    plant(kind, entry)
    os.chmod(entry, 0o666)
    with pytest.warns(UserWarning, match="writable by"):
        assert value(compiled.cached_function(KEY, NAME, good)) == 6.0


def test_no_other_temporary_directory():
    """The JIT directory of old (tempfile.gettempdir()/errbudget-casadi-<uid>) is gone; the cache's temporary
    files are made inside the checked directory."""
    import inspect

    src = inspect.getsource(compiled)
    assert "gettempdir" not in src and "errbudget-casadi" not in src
    for call in ("mkdtemp(", "mkstemp("):
        for line in [ln for ln in src.splitlines() if call in ln]:
            assert "dir=" in line, line


def test_the_real_cache_still_loads():
    """The package's own functions build or load in the user's cache as before (nothing refused there)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        f = compiled.estimator_function("rotated", False)
    assert f.n_in() == 2


# ----------------------------------------------------------------- the directories above (issue 24, S4)
@pytest.fixture
def xdg(tmp_path, monkeypatch):
    """The cache found through $XDG_CACHE_HOME (no $ERRBUDGET_CACHE_DIR): returns a function that points
    $XDG_CACHE_HOME at a path and gives the versioned directory it implies."""
    monkeypatch.delenv("ERRBUDGET_CACHE_DIR", raising=False)

    def at(path):
        monkeypatch.setenv("XDG_CACHE_HOME", str(path))
        return path / "errbudget" / f"casadi-{__version__}"

    return at


def assert_nothing_cached(below, reason):
    """cache_dir() refuses with ``reason``, the function is built uncached, and nothing is created below ``below``
    (whose listing is taken before)."""
    before = sorted(str(p) for p in below.rglob("*"))
    with pytest.warns(UserWarning) as record:
        assert compiled.cache_dir() is None
    assert_refused(record, reason)
    build, calls = built()
    with pytest.warns(UserWarning, match="not caching"):
        assert value(compiled.cached_function(KEY, NAME, build)) == 6.0
    with pytest.warns(UserWarning, match="not caching"):
        assert value(compiled.cached_function(KEY, NAME, build)) == 6.0
    assert len(calls) == 2  # nothing stored, nothing loaded
    assert sorted(str(p) for p in below.rglob("*")) == before


@pytest.mark.parametrize("depth", [0, 2])
def test_a_world_writable_xdg_cache_home_is_refused(tmp_path, xdg, depth):
    """``XDG_CACHE_HOME`` world-writable (0777, not sticky), or a directory below one: the cache's own directory
    and its parent were created private and accepted, although anyone could rename them away and plant a cache
    of their own in their place."""
    ww = tmp_path / "ww"
    ww.mkdir()
    os.chmod(ww, 0o777)
    home = ww / "a" / "b" if depth else ww
    xdg(home)
    assert_nothing_cached(ww, f"{ww}, above the cache directory, is writable by group and others without the "
                              "sticky bit (mode 777)")


def test_a_group_writable_directory_above_is_refused(tmp_path, xdg):
    gw = tmp_path / "gw"
    (gw / "cache").mkdir(parents=True)
    os.chmod(gw, 0o775)
    xdg(gw / "cache")
    assert_nothing_cached(gw, "is writable by group without the sticky bit (mode 775)")


def test_a_link_above_to_a_world_writable_directory_is_refused(tmp_path, xdg):
    ww = tmp_path / "ww"
    ww.mkdir()
    os.chmod(ww, 0o777)
    os.symlink(ww, tmp_path / "link")
    xdg(tmp_path / "link" / "cache")
    assert_nothing_cached(ww, "is writable by group and others without the sticky bit")


@pytest.mark.skipif(not ROOT, reason="needs root to chown to another user")
def test_a_directory_above_owned_by_another_user_is_refused(tmp_path, xdg):
    theirs = tmp_path / "theirs"
    (theirs / "cache").mkdir(parents=True)
    os.chown(theirs, NOBODY, NOBODY)
    xdg(theirs / "cache")
    assert_nothing_cached(theirs, f"{theirs}, above the cache directory, is owned by uid 65534")


def test_a_sticky_world_writable_directory_above_is_accepted(tmp_path, xdg):
    """As /tmp: others may add entries to a sticky directory, not rename or delete this user's."""
    st = tmp_path / "sticky"
    st.mkdir()
    os.chmod(st, 0o1777)
    d = xdg(st / "mine")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert compiled.cache_dir() == d
        build, calls = built()
        assert value(compiled.cached_function(KEY, NAME, build)) == 6.0
        assert value(compiled.cached_function(KEY, NAME, build)) == 6.0
    assert len(calls) == 1
    for p in (st / "mine", st / "mine" / "errbudget", d):  # the missing directories were made private
        assert os.lstat(p).st_mode & 0o777 == 0o700


def test_a_directory_above_made_world_writable_later_is_refused_at_the_next_load(tmp_path, xdg):
    home = tmp_path / "home"
    home.mkdir()
    d = xdg(home / "cache")
    build, calls = built()
    assert value(compiled.cached_function(KEY, NAME, build)) == 6.0 and compiled.cache_dir() == d
    os.chmod(home, 0o777)
    with pytest.warns(UserWarning, match="writable by group and others without the sticky bit"):
        assert value(compiled.cached_function(KEY, NAME, build)) == 6.0
    assert len(calls) == 2  # the stored entry was not loaded
