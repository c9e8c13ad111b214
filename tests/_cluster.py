"""A real Dask cluster on 127.0.0.1 for tests: ``dask scheduler`` and ``dask worker`` as separate processes.

Nothing here runs in the test's own process except the :class:`distributed.Client`: the scheduler and
every worker are child processes started from the ``dask`` command of the interpreter running the tests
(``Path(sys.executable).parent / "dask"``, the console script of the ``dask`` package, whose
``scheduler`` and ``worker`` subcommands come from ``distributed``).

- :func:`find_dask` locates the command, or raises :class:`DaskMissing` with the reason. The environment
  variable ``ERRBUDGET_DASK``, when set, is used instead of the search (a path that does not exist makes
  the cluster "missing": this is how the skip path is exercised, e.g. ``ERRBUDGET_DASK=/nonexistent``).
- :func:`require_dask` is for tests: it skips the test when the command is missing, except when the
  environment variable ``CI`` is ``true`` (any case), where it fails the test instead (the rule of
  ``tests/_browser.py``'s ``require_browser``).
- :class:`Cluster` is the cluster as a context manager: ``with Cluster(n_workers=2) as c:`` starts the
  scheduler, waits for its address, starts the workers, waits until the scheduler has them all, and on
  leaving stops everything (workers, then scheduler), also when the body raised.
- :func:`cluster` is a function-scoped pytest fixture yielding a started :class:`Cluster` (2 workers of 1
  thread, or the keyword arguments of an indirect parametrisation).
- :func:`unreachable_address` is a ``tcp://127.0.0.1:PORT`` where nothing listens.
- :func:`as_another_user` runs clients in child processes under another uid (``nobody``) that try to
  run code on a scheduler without (or, as a control, with) its credentials, and reports what happened.
- :func:`write_tls_files` writes a self-signed certificate and its key (PEM files, made with
  ``cryptography``), and :func:`security_of` is the client's :class:`distributed.security.Security` for them;
  ``Cluster(tls=True)`` starts the scheduler and the workers on ``tls://`` with such files of its own
  (mutual TLS: every connection must present a certificate the cluster's CA signed).

Workers run **without a nanny** (``--no-nanny``) by default: the process started is the worker itself,
so its pid is the one the scheduler reports, and :meth:`Cluster.kill_worker` (SIGKILL) really removes a
worker from the cluster. With a nanny (``nanny=True``) the nanny would restart a worker process that
died, so the cluster would not lose a worker; ``kill_worker`` then kills the nanny and its worker together
(the whole process group), which again removes the worker for good.

Every process is started in a new session (its own process group), with ``PR_SET_PDEATHSIG`` = SIGKILL on
Linux (so it dies if the test process dies without cleaning up, e.g. on SIGKILL: checked; note that the
signal fires when the *thread* that started the cluster ends, so start it from a thread that outlives it,
normally the main thread), and with ``cwd`` and
``--local-directory`` in the cluster's own temporary directory, whose path is on every command line (see
:meth:`Cluster.leftover_processes`). The environment of the children is :func:`cluster_env`: one thread
for BLAS/OpenMP/Numba, and ``PYTHONPATH`` starting with the repository (so that ``errbudget`` is the one
of this checkout) and ``tests/`` (so that functions defined in test modules, which cloudpickle pickles by
reference, can be imported by the workers).

Example (in a test)::

    from _cluster import Cluster, cluster  # noqa: F401  (the fixture)

    def test_map(cluster):
        with cluster.client() as client:
            assert client.gather(client.map(abs, [-1, -2])) == [1, 2]
"""
from __future__ import annotations

import contextlib
import ctypes
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import shutil
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import NamedTuple

import pytest

__all__ = ["DaskMissing", "ClusterError", "Cluster", "TLSFiles", "find_dask", "require_dask", "cluster_env",
           "unreachable_address", "write_tls_files", "security_of", "as_another_user", "OTHER_UID", "cluster", "BLAS_THREAD_VARIABLES"]

REPO = Path(__file__).resolve().parent.parent
TESTS = Path(__file__).resolve().parent
#: Environment variables set to ``"1"`` in every process of the cluster (one thread per library pool).
BLAS_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS",
                         "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS", "NUMBA_NUM_THREADS")
_INSTALL_HINT = "install the test dependencies dask and distributed in the interpreter running the tests"
_TAIL = 4000  # characters of a process's stderr shown in an error message


class DaskMissing(RuntimeError):
    """The ``dask`` command or the ``distributed`` package is not available; the message says which."""


class ClusterError(RuntimeError):
    """The cluster did not start (a process exited, or a wait timed out); the message has its stderr."""


def _executable(path):
    return path is not None and os.path.isfile(path) and os.access(path, os.X_OK)


def find_dask():
    """Path of the ``dask`` command that starts schedulers and workers.

    Looks at ``$ERRBUDGET_DASK`` (only, when set), else ``dask`` next to ``sys.executable`` (the
    interpreter's own ``bin/``, not resolved through symlinks, so a virtual environment's), else ``dask``
    on ``PATH``. The ``distributed`` package must be importable in this process too (for the Client).

    Returns
    -------
    str
        Path of the executable; ``[path, "scheduler", ...]`` and ``[path, "worker", ...]`` are the
        commands.

    Raises
    ------
    DaskMissing
        When no executable is found or ``distributed`` cannot be imported; the message lists what was tried.
    """
    override = os.environ.get("ERRBUDGET_DASK")
    missing = []
    path = None
    if override:
        path = override if _executable(override) else None
        tried = [f"$ERRBUDGET_DASK={override}"]
    else:
        local = os.path.join(os.path.dirname(os.path.abspath(sys.executable)), "dask")
        tried = [local, "dask on PATH"]
        path = local if _executable(local) else shutil.which("dask")
        path = path if _executable(path) else None
    if path is None:
        missing.append("no dask command (tried " + ", ".join(tried) + ")")
    try:
        import distributed  # noqa: F401
    except ImportError:
        missing.append("the Python package distributed is not installed")
    if missing:
        raise DaskMissing("; ".join(missing))
    return path


def _in_ci():
    return os.environ.get("CI", "").strip().lower() == "true"


def require_dask():
    """Path of the ``dask`` command, or skip the calling test (fail it under CI).

    Returns
    -------
    str
        What :func:`find_dask` returns.

    Notes
    -----
    When :func:`find_dask` raises, the test is skipped with ``"<why>: install the test dependencies ..."``;
    when the environment variable ``CI`` is ``true`` (any case) it fails instead, so that CI cannot pass
    with the cluster tests silently skipped.
    """
    try:
        return find_dask()
    except DaskMissing as err:
        msg = f"{err}: {_INSTALL_HINT}"
    # outside the except clause, so that the report is this one line, not a chained traceback
    if _in_ci():
        pytest.fail(f"CI=true and dask is missing: {msg}", pytrace=False)
    pytest.skip(msg)


def cluster_env(extra=None):
    """Environment of the cluster's processes.

    Parameters
    ----------
    extra : mapping of str to str or None
        Variables set last (they win over everything below).

    Returns
    -------
    dict of str to str
        A copy of ``os.environ`` with every name of :data:`BLAS_THREAD_VARIABLES` set to ``"1"``,
        ``PYTHONPATH`` = the repository, ``tests/``, then the inherited ``PYTHONPATH``;
        ``PYTHONUNBUFFERED=1`` (stderr logs arrive as they are written) and ``MPLBACKEND=Agg``.
    """
    env = dict(os.environ)
    for name in BLAS_THREAD_VARIABLES:
        env[name] = "1"
    parts = [str(REPO), str(TESTS)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
    env["PYTHONPATH"] = os.pathsep.join(parts)
    env["PYTHONUNBUFFERED"] = "1"
    env["MPLBACKEND"] = "Agg"
    if extra:
        env.update({str(k): str(v) for k, v in extra.items()})
    return env


def unreachable_address():
    """A TCP address on 127.0.0.1 where nothing listens.

    Returns
    -------
    str
        ``"tcp://127.0.0.1:PORT"``: a port the kernel handed out to a socket that was then closed without
        listening, so a connection to it is refused (unless another process happens to bind it meanwhile).
    """
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    return f"tcp://127.0.0.1:{port}"


class TLSFiles(NamedTuple):
    """Paths of the PEM files of :func:`write_tls_files`."""

    ca_file: Path
    cert: Path
    key: Path


def write_tls_files(directory, name="dask-test"):
    """A new self-signed certificate (its own CA) and its private key, as PEM files.

    The scheme of :meth:`distributed.security.Security.temporary` (RSA 2048, SHA-256, valid a day), written to
    files, as a real cluster's ``--tls-ca-file``, ``--tls-cert`` and ``--tls-key`` are: every role (scheduler,
    workers, clients) uses the same pair, and only a peer presenting a certificate signed by it is accepted.

    Parameters
    ----------
    directory : str or os.PathLike
        Where the files go (created if missing).
    name : str
        The certificate's common name and the files' stem.

    Returns
    -------
    TLSFiles
        ``ca_file`` and ``cert`` (the same file: the certificate is its own CA) and ``key`` (mode 0600).
    """
    import datetime

    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import rsa
    from cryptography.x509.oid import NameOID

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    key = rsa.generate_private_key(public_exponent=65537, key_size=2048)
    subject = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, name)])
    now = datetime.datetime.now(tz=datetime.timezone.utc)
    cert = (x509.CertificateBuilder().subject_name(subject).issuer_name(subject).public_key(key.public_key())
            .serial_number(x509.random_serial_number()).not_valid_before(now - datetime.timedelta(minutes=5))
            .not_valid_after(now + datetime.timedelta(days=1))
            .add_extension(x509.SubjectAlternativeName([x509.DNSName(name)]), critical=False)
            .sign(key, hashes.SHA256()))
    cert_path, key_path = directory / f"{name}.crt", directory / f"{name}.key"
    cert_path.write_bytes(cert.public_bytes(serialization.Encoding.PEM))
    fd = os.open(key_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "wb") as fh:
        fh.write(key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                                   serialization.NoEncryption()))
    return TLSFiles(cert_path, cert_path, key_path)


def security_of(files):
    """The client's security configuration for the files of :func:`write_tls_files`.

    Parameters
    ----------
    files : TLSFiles

    Returns
    -------
    distributed.security.Security
        ``require_encryption=True``, with ``files`` as CA, client certificate and key.
    """
    from distributed.security import Security

    return Security(require_encryption=True, tls_ca_file=str(files.ca_file), tls_client_cert=str(files.cert),
                    tls_client_key=str(files.key))


#: the uid of :func:`as_another_user`: ``nobody``
OTHER_UID = 65534

_INTRUDER = r"""
import json, os, socket, ssl, sys

from distributed import Client
from distributed.security import Security


def failure(exc):
    import traceback

    where = [f"{f.filename}:{f.lineno}" for f in traceback.extract_tb(exc.__traceback__)[-4:]]
    return {"outcome": "refused", "type": type(exc).__name__, "mro": [k.__name__ for k in type(exc).__mro__],
            "error": " ".join(str(exc).split())[:300], "where": where}


def attempt(address, security, timeout="5s"):
    try:
        with Client(address, security=security, timeout=timeout, set_as_default=False) as c:
            return {"outcome": "ran", "value": c.submit(os.getuid, pure=False).result(timeout=30)}
    except BaseException as exc:
        return failure(exc)


def raw_tls(address):  # a TLS handshake with no client certificate, then bytes
    host, port = address.split("//", 1)[1].rsplit(":", 1)
    ctx = ssl.create_default_context()
    ctx.check_hostname, ctx.verify_mode = False, ssl.CERT_NONE
    try:
        with socket.create_connection((host, int(port)), timeout=5) as s, ctx.wrap_socket(s) as t:
            t.sendall(bytes(64))
            data = t.recv(1 << 16)
    except BaseException as exc:
        return failure(exc)
    return {"outcome": "ran" if data else "refused", "type": "EOF", "mro": [], "error": repr(data[:60])}


address, uid, what = sys.argv[1], int(sys.argv[2]), sys.argv[3]
given = json.loads(sys.stdin.read() or "null")
rest = address.split("//", 1)[1]
security = {"tcp": None, "tls_without_certificate": Security(require_encryption=True),
            "tls_other_credential": Security.temporary(),  # a credential of its own, not the cluster's
            "tls_given_credential": None if given is None else Security(require_encryption=True, **given)}.get(what)
target = "tcp://" + rest if what == "tcp" else address
# still root: load what the attempts import lazily (this interpreter's files may be unreadable to the other uid)
attempt("tcp://127.0.0.1:1", None, timeout="0.5s")
os.setgroups([])
os.setgid(uid)
os.setuid(uid)
ids = {"uid": os.getuid(), "euid": os.geteuid(), "gid": os.getgid(), "groups": os.getgroups()}
try:
    os.setuid(0)
    ids["regained_root"] = True
except PermissionError:
    ids["regained_root"] = False
out = {"ids": ids, what: raw_tls(address) if what == "raw_tls" else attempt(target, security)}
print("RESULT " + json.dumps(out))
"""


def as_another_user(address, credentials=None, uid=OTHER_UID, timeout=120.0, only=None):
    """Try, from processes under another uid, to run ``os.getuid`` on the workers of ``address``.

    One child process per attempt (so that no attempt inherits another's connections). Each starts as this
    process's user (root: only root can change its uid), loads what it needs, drops to ``uid`` (supplementary
    groups, gid, uid; it checks it cannot regain root), and only then connects. Against a ``tls://`` address
    the attempts are a plain ``tcp://`` connection to its port, TLS without a certificate, TLS with a
    credential of its own (``Security.temporary()``), and a bare TLS handshake without a client certificate;
    against any other address, a plain connection; and with ``credentials``, the cluster's own (a control:
    what the same child can do when it has them).

    Parameters
    ----------
    address : str
        The scheduler.
    credentials : dict or None
        ``tls_ca_file``, ``tls_client_cert``, ``tls_client_key`` (PEM text or paths) handed to the child on
        its stdin, before it drops its uid.
    uid : int
        The other user (also its gid).
    timeout : float
        Bound (s) on each child.
    only : sequence of str, optional
        Run only these attempts (names as in the result).

    Returns
    -------
    dict
        ``"ids"`` (the children's uid, euid, gid, groups after the drop, and ``regained_root``; a list of the
        different ones if they differ), and per attempt (``"tcp"``, ``"tls_without_certificate"``,
        ``"tls_other_credential"``, ``"raw_tls"``, ``"tls_given_credential"``) ``{"outcome": "ran", "value":
        <the worker's uid>}`` or ``{"outcome": "refused", "type", "mro", "error", "where"}`` (the exception's
        class, its bases, message and last frames).

    Raises
    ------
    RuntimeError
        When a child does not print its result (its stderr in the message).
    """
    import json

    attempts = ["tcp"]
    if address.startswith("tls://"):
        attempts += ["tls_without_certificate", "tls_other_credential", "raw_tls"]
    if credentials is not None:
        attempts.append("tls_given_credential")
    if only is not None:
        unknown = set(only) - set(attempts)
        if unknown:
            raise ValueError(f"only: {sorted(unknown)} are not attempts against {address} (those: {attempts})")
        attempts = [a for a in attempts if a in only]
    def child(what):
        return subprocess.run([sys.executable, "-c", _INTRUDER, address, str(uid), what],
                              input=json.dumps(credentials), capture_output=True, text=True, timeout=timeout, cwd="/",
                              env={**cluster_env(), "TMPDIR": "/tmp"})

    with ThreadPoolExecutor(len(attempts)) as pool:  # at once: most of each attempt is a wait for its refusal
        procs = list(pool.map(child, attempts))
    out, ids = {}, []
    for what, p in zip(attempts, procs):
        line = next((ln for ln in p.stdout.splitlines() if ln.startswith("RESULT ")), None)
        if line is None:
            raise RuntimeError(f"the child under uid {uid} ({what}) printed no result (exit {p.returncode}):\n"
                               f"{_cut(p.stderr)}")
        result = json.loads(line[len("RESULT "):])
        out[what] = result[what]
        if result["ids"] not in ids:
            ids.append(result["ids"])
    out["ids"] = ids[0] if len(ids) == 1 else ids
    return out


def _cut(text, n=_TAIL):
    text = text.strip()
    return text if len(text) <= n else "..." + text[-n:]


def _die_with_parent():
    """``preexec_fn``: the child receives SIGKILL when the thread that started it ends (Linux only)."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):  # not Linux: the process groups of close() remain
        pass


def _tail(path, n=_TAIL):
    try:
        text = Path(path).read_text(errors="replace")
    except OSError:
        return "(no stderr file)"
    text = text.strip()
    return text if len(text) <= n else "..." + text[-n:]


def _signal_group(proc, sig):
    """Send ``sig`` to the process group of ``proc`` (its session, led by ``proc``); quiet if it is gone."""
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, sig)


class Cluster:
    """A Dask scheduler and ``n_workers`` workers on 127.0.0.1, each a separate process; a context manager.

    Parameters
    ----------
    n_workers : int
        Number of worker processes (>= 1).
    nthreads : int
        Threads per worker (``--nthreads``, >= 1).
    nanny : bool
        Start workers under a nanny (``--nanny``). Default False: ``--no-nanny``, so that the started
        process is the worker and killing it removes the worker (a nanny restarts a dead worker).
    timeout : float
        Bound (s) on each wait of the start-up: the scheduler's address, then all workers registered.
    directory : str or os.PathLike or None
        Where the scheduler file, the worker directories and the logs go; a new temporary directory
        (removed by :meth:`close`) when None.
    env : mapping of str to str or None
        Extra environment variables of every process (see :func:`cluster_env`).
    scheduler_args, worker_args : sequence of str
        Extra command-line arguments of ``dask scheduler`` and of each ``dask worker``.
    tls : bool
        Listen and connect on ``tls://`` only, with certificate files of the cluster's own
        (:func:`write_tls_files` in ``<directory>/tls``; ``--tls-ca-file``, ``--tls-cert``, ``--tls-key`` of
        every process). Default False: plain ``tcp://``, no authentication.

    Attributes
    ----------
    address : str or None
        The scheduler's address, ``"tcp://127.0.0.1:PORT"`` (``"tls://..."`` with ``tls``), once started.
    tls_files : TLSFiles or None
        With ``tls``, once started: the cluster's certificate and key files.
    security : distributed.security.Security or None
        With ``tls``, once started: the client's configuration for them (:func:`security_of`); every client of
        this class uses it.
    scheduler : subprocess.Popen or None
        The scheduler process.
    workers : list of subprocess.Popen
        The worker processes, in start order (with a nanny: the nannies).
    directory : pathlib.Path
        The cluster's directory (``scheduler.json``, ``scheduler.log``, ``worker-<i>/``, ``worker-<i>.log``).
    startup_seconds : float or None
        Wall time (s) of :meth:`start`, from the scheduler's launch to all workers registered.

    Raises
    ------
    DaskMissing
        On starting, when :func:`find_dask` does.
    ClusterError
        On starting, when a process exits or a wait times out; the message carries the process's stderr.
        Everything started so far is stopped first.

    Examples
    --------
    ::

        with Cluster(n_workers=2) as c, c.client() as client:
            client.submit(sum, [1, 2]).result()
    """

    def __init__(self, n_workers=2, nthreads=1, nanny=False, timeout=30.0, directory=None, env=None,
                 scheduler_args=(), worker_args=(), tls=False):
        if isinstance(n_workers, bool) or not isinstance(n_workers, int) or n_workers < 1:
            raise ValueError(f"n_workers: expected an integer >= 1, got {n_workers!r}")
        if isinstance(nthreads, bool) or not isinstance(nthreads, int) or nthreads < 1:
            raise ValueError(f"nthreads: expected an integer >= 1, got {nthreads!r}")
        if not timeout > 0:
            raise ValueError(f"timeout: expected a positive number of seconds, got {timeout!r}")
        self.n_workers, self.nthreads, self.nanny, self.timeout = n_workers, nthreads, bool(nanny), float(timeout)
        self._own_directory = directory is None
        self._directory_arg = directory
        self.directory = None
        self.env = cluster_env(env)
        self.scheduler_args, self.worker_args = list(scheduler_args), list(worker_args)
        self.tls = bool(tls)
        self.tls_files = None
        self.security = None
        self.address = None
        self.scheduler = None
        self.workers = []
        self.startup_seconds = None
        self._clients = []
        self._logs = {}

    # ------------------------------------------------------------------ life cycle
    def _spawn(self, argv, log):
        fh = open(log, "wb")
        try:
            proc = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=fh, stderr=subprocess.STDOUT,
                                    cwd=self.directory, env=self.env, start_new_session=True,
                                    preexec_fn=_die_with_parent if sys.platform.startswith("linux") else None)
        finally:
            fh.close()
        self._logs[proc.pid] = log
        return proc

    def log(self, proc):
        """The output (stdout and stderr) of one of the cluster's processes so far.

        Parameters
        ----------
        proc : subprocess.Popen
            :attr:`scheduler` or one of :attr:`workers`.

        Returns
        -------
        str
            The log's last 4000 characters.
        """
        return _tail(self._logs.get(proc.pid, ""))

    def _fail(self, what, proc):
        status = "running" if proc.poll() is None else f"exited with code {proc.returncode}"
        msg = f"{what} ({' '.join(map(str, proc.args))}; {status}); its output:\n{self.log(proc)}"
        self.close()
        raise ClusterError(msg)

    def _wait_scheduler_file(self, path):
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline:
            if self.scheduler.poll() is not None:
                self._fail("the scheduler exited before writing its address", self.scheduler)
            with contextlib.suppress(OSError, ValueError):
                address = json.loads(path.read_text())["address"]
                if address:
                    return address
            time.sleep(0.05)
        self._fail(f"the scheduler wrote no address to {path} within {self.timeout:g} s", self.scheduler)

    def start(self):
        """Start the scheduler and the workers and wait until the scheduler has them all (done by ``with``).

        Returns
        -------
        Cluster
            ``self``.

        Raises
        ------
        DaskMissing
            When :func:`find_dask` does.
        ClusterError
            When a process exits early or a wait exceeds :attr:`timeout`.
        """
        if self.scheduler is not None:
            return self
        dask = find_dask()
        t0 = time.perf_counter()
        if self._own_directory:
            self.directory = Path(tempfile.mkdtemp(prefix="errbudget-cluster-"))
        else:
            self.directory = Path(self._directory_arg).resolve()
            self.directory.mkdir(parents=True, exist_ok=True)
        try:
            sfile = self.directory / "scheduler.json"
            tls_args = []
            if self.tls:
                self.tls_files = write_tls_files(self.directory / "tls")
                self.security = security_of(self.tls_files)
                tls_args = ["--protocol", "tls", "--tls-ca-file", str(self.tls_files.ca_file),
                            "--tls-cert", str(self.tls_files.cert), "--tls-key", str(self.tls_files.key)]
            self.scheduler = self._spawn(
                [dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                 "--dashboard-address", "127.0.0.1:0", *tls_args,
                 "--scheduler-file", str(sfile), *self.scheduler_args], self.directory / "scheduler.log")
            self.address = self._wait_scheduler_file(sfile)
            for i in range(self.n_workers):
                wdir = self.directory / f"worker-{i}"
                wdir.mkdir(exist_ok=True)
                self.workers.append(self._spawn(
                    [dask, "worker", self.address, "--host", "127.0.0.1", "--nthreads", str(self.nthreads),
                     "--nworkers", "1", "--nanny" if self.nanny else "--no-nanny", "--no-dashboard",
                     "--dashboard-address", "127.0.0.1:0", *tls_args,
                     "--name", f"worker-{i}", "--local-directory", str(wdir), *self.worker_args],
                    self.directory / f"worker-{i}.log"))
            self._wait_workers()
        except BaseException:
            self.close()
            raise
        self.startup_seconds = time.perf_counter() - t0
        return self

    def _wait_workers(self):
        from distributed import Client

        deadline = time.monotonic() + self.timeout
        dead = None
        # the client is closed before _fail stops the cluster (else it logs its lost connection)
        with Client(self.address, timeout=f"{self.timeout}s", security=self.security, set_as_default=False) as client:
            while dead is None:
                dead = next((w for w in self.workers if w.poll() is not None), None)
                if dead is not None:
                    break
                try:
                    client.wait_for_workers(self.n_workers, timeout=min(1.0, max(deadline - time.monotonic(), 0.1)))
                    return
                except TimeoutError:
                    if time.monotonic() >= deadline:
                        break
            have = len(client.scheduler_info(n_workers=-1)["workers"])
        if dead is not None:
            self._fail("a worker exited during start-up", dead)
        self._fail(f"the scheduler has {have} of {self.n_workers} workers after {self.timeout:g} s; "
                   f"the last worker", self.workers[-1])

    def close(self, grace=10.0):
        """Stop every process of the cluster: clients, workers, then the scheduler (done on leaving ``with``).

        Parameters
        ----------
        grace : float
            Seconds each group of processes (the workers together, then the scheduler) is given to exit after
            SIGTERM before SIGKILL.

        Returns
        -------
        None

        Notes
        -----
        Each signal goes to the process's whole group (``os.killpg``), so children of a worker (a nanny's
        worker, a process pool) go too; a last SIGKILL to every group follows, for what ignored SIGTERM.
        The cluster's own temporary directory is removed. Safe to call twice.
        """
        clients, self._clients = self._clients, []
        for c in clients:
            with contextlib.suppress(Exception):
                c.close(timeout=2)
        groups = [[w for w in self.workers], [self.scheduler] if self.scheduler is not None else []]
        for procs in groups:
            for p in procs:
                if p.poll() is None:
                    _signal_group(p, signal.SIGTERM)
            deadline = time.monotonic() + grace
            for p in procs:
                with contextlib.suppress(subprocess.TimeoutExpired):
                    p.wait(timeout=max(deadline - time.monotonic(), 0.01))
            for p in procs:
                # the leader may have exited while a child of it lives on in the group
                _signal_group(p, signal.SIGKILL)
                if p.poll() is None:
                    p.wait()
        if self._own_directory and self.directory is not None:
            shutil.rmtree(self.directory, ignore_errors=True)

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.close()
        return False

    # ------------------------------------------------------------------ use
    def client(self, **kwargs):
        """A new :class:`distributed.Client` connected to the scheduler (closed by :meth:`close` at the latest).

        Parameters
        ----------
        **kwargs
            Passed to :class:`distributed.Client`; ``timeout`` defaults to :attr:`timeout` seconds and
            ``security`` to :attr:`security`.

        Returns
        -------
        distributed.Client
            Also a context manager (``with c.client() as client:``).
        """
        from distributed import Client

        kwargs.setdefault("timeout", f"{self.timeout}s")
        kwargs.setdefault("security", self.security)
        c = Client(self.address, **{"set_as_default": False, **kwargs})
        self._clients.append(c)
        return c

    def kill_worker(self, i):
        """SIGKILL worker ``i`` and its children (its process group) and wait until it has exited.

        Parameters
        ----------
        i : int
            Index into :attr:`workers`.

        Returns
        -------
        int
            The pid of the killed process.

        Notes
        -----
        The scheduler learns of the death when the worker's connection closes (at once on 127.0.0.1 after
        SIGKILL: the kernel closes the sockets); use :meth:`wait_for_worker_count` to wait for it.
        """
        p = self.workers[i]
        _signal_group(p, signal.SIGKILL)
        p.wait()
        return p.pid

    def worker_info(self):
        """The scheduler's view of its workers, with each worker's pid.

        Returns
        -------
        dict of str to dict
            Worker address to ``Client.scheduler_info(n_workers=-1)["workers"][address]`` (``"name"``,
            ``"nthreads"``, ``"memory_limit"``...) plus ``"pid"``: the pid the worker registered with,
            read from the scheduler's ``WorkerState`` (distributed 2026.11 leaves it out of
            ``scheduler_info``).
        """
        from distributed import Client

        def pids(dask_scheduler):  # nested, so that cloudpickle sends it by value
            return {a: ws.pid for a, ws in dask_scheduler.workers.items()}

        with Client(self.address, timeout=f"{self.timeout}s", security=self.security, set_as_default=False) as c:
            info = {a: dict(w) for a, w in c.scheduler_info(n_workers=-1)["workers"].items()}
            for a, pid in c.run_on_scheduler(pids).items():
                info.setdefault(a, {})["pid"] = pid
        return info

    def wait_for_worker_count(self, n, timeout=None):
        """Wait until the scheduler has exactly ``n`` workers.

        Parameters
        ----------
        n : int
            Number of workers.
        timeout : float or None
            Bound (s); :attr:`timeout` when None.

        Returns
        -------
        float
            Seconds waited.

        Raises
        ------
        TimeoutError
            When the count is still different after ``timeout``.
        """
        from distributed import Client

        timeout = self.timeout if timeout is None else float(timeout)
        t0 = time.monotonic()
        with Client(self.address, timeout=f"{self.timeout}s", security=self.security, set_as_default=False) as c:
            while True:
                have = len(c.scheduler_info(n_workers=-1)["workers"])
                if have == n:
                    return time.monotonic() - t0
                if time.monotonic() - t0 > timeout:
                    raise TimeoutError(f"n: the scheduler has {have} workers, not {n}, after {timeout:g} s")
                time.sleep(0.05)

    def processes(self):
        """Every live process of the cluster: the started ones and their descendants.

        Returns
        -------
        list of int
            Pids (needs ``psutil`` for descendants; without it, the started processes only).
        """
        pids = []
        for p in [self.scheduler, *self.workers]:
            if p is None or p.poll() is not None:
                continue
            pids.append(p.pid)
            try:
                import psutil

                pids.extend(c.pid for c in psutil.Process(p.pid).children(recursive=True))
            except ImportError:
                pass
            except Exception:  # psutil.NoSuchProcess: it exited meanwhile
                pass
        return pids

    def leftover_processes(self):
        """Live processes whose command line mentions the cluster's directory (every process it started does).

        Returns
        -------
        list of tuple
            ``(pid, command line)`` per process, zombies excluded; empty after a clean :meth:`close`.
            Read from ``/proc`` (Linux), or with ``psutil`` when ``/proc`` is absent.
        """
        mark = str(self.directory)
        found = []
        proc = Path("/proc")
        if proc.is_dir():
            for d in proc.iterdir():
                if not d.name.isdigit():
                    continue
                try:
                    cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
                    state = (d / "stat").read_text().rsplit(")", 1)[1].split()[0]
                except (OSError, IndexError):
                    continue
                if mark in cmd and state != "Z":
                    found.append((int(d.name), cmd.strip()))
            return found
        import psutil

        for p in psutil.process_iter(["pid", "cmdline", "status"]):
            cmd = " ".join(p.info["cmdline"] or [])
            if mark in cmd and p.info["status"] != psutil.STATUS_ZOMBIE:
                found.append((p.info["pid"], cmd))
        return found


@pytest.fixture
def cluster(request):
    """A started :class:`Cluster` (2 workers of 1 thread, no nanny), stopped after the test.

    Import it into a test module (``from _cluster import cluster``) and take ``cluster`` as an argument.
    Other arguments come through an indirect parametrisation, a dict of :class:`Cluster`'s keywords::

        @pytest.mark.parametrize("cluster", [{"n_workers": 3}], indirect=True)
        def test_three(cluster): ...

    Skipped (failed under ``CI=true``) when :func:`require_dask` does.

    Yields
    ------
    Cluster
        Started; every process is stopped after the test, whether it passed or not.
    """
    require_dask()
    kwargs = dict(getattr(request, "param", None) or {})
    with Cluster(**kwargs) as c:
        yield c
