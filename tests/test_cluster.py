"""A real Dask cluster on 127.0.0.1 (tests/_cluster.py): separate processes, work spread over them, a worker
killed mid-map, an unreachable scheduler, and nothing left running afterwards.

Skipped without the ``dask`` command (failed instead under ``CI=true``).
"""
from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np
import pytest

from _cluster import (BLAS_THREAD_VARIABLES, Cluster, ClusterError, DaskMissing, cluster, cluster_env,  # noqa: F401
                      find_dask, require_dask, unreachable_address)

N_TASKS = 40
KILL_AFTER = 10


def _sleep_pid(i):
    """A task: sleep 0.1 s, return ``(i, pid of the process that ran it)``."""
    time.sleep(0.1)
    return i, os.getpid()


def _alive(pid):
    """Whether ``pid`` is a live process (a zombie is not)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        if Path("/proc").is_dir():
            return False
        import psutil

        return psutil.pid_exists(pid) and psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def _parent(pid):
    stat = Path(f"/proc/{pid}/stat").read_text()
    return int(stat.rsplit(")", 1)[1].split()[1])


@pytest.fixture(scope="module")
def shared_cluster():
    """One started :class:`Cluster` (as the ``cluster`` fixture: 2 workers of 1 thread, no nanny) for the tests of
    this module that only use it (none kills a worker or stops a process): a start costs seconds."""
    require_dask()
    with Cluster() as c:
        yield c


def test_scheduler_and_workers_are_separate_processes(shared_cluster):
    cluster = shared_cluster
    me = os.getpid()
    procs = [cluster.scheduler, *cluster.workers]
    pids = [p.pid for p in procs]
    assert len(cluster.workers) == 2
    assert me not in pids and len(set(pids)) == 3
    assert all(p.poll() is None for p in procs)
    assert all(_parent(pid) == me for pid in pids)  # our children, started directly (no shell)
    assert cluster.address.startswith("tcp://127.0.0.1:")
    info = cluster.worker_info()
    # the scheduler's own record: 2 workers, registered with the pids of the processes we started
    assert len(info) == 2
    assert {w["pid"] for w in info.values()} == {p.pid for p in cluster.workers}
    assert {w["name"] for w in info.values()} == {"worker-0", "worker-1"}
    assert all(w["nthreads"] == 1 for w in info.values())
    with cluster.client() as client:
        # and the workers themselves agree (Client.run executes os.getpid on each)
        assert set(client.run(os.getpid).values()) == {p.pid for p in cluster.workers}
        # one BLAS/OpenMP thread in the workers, and this checkout's errbudget
        env = client.run(lambda: (os.environ.get("OMP_NUM_THREADS"), os.environ.get("OPENBLAS_NUM_THREADS"),
                                  __import__("errbudget").__file__))
    root = Path(__file__).resolve().parent.parent
    for omp, openblas, path in env.values():
        assert omp == openblas == "1"
        assert Path(path).resolve().is_relative_to(root)


def test_cluster_env_sets_one_thread_whatever_it_inherits(monkeypatch):
    """``make test`` itself runs with one BLAS thread, so the workers' ``"1"`` above could be inherited: the
    cluster's environment must set it over any other inherited value (and keep the rest of the environment)."""
    for name in BLAS_THREAD_VARIABLES:
        monkeypatch.setenv(name, "3")
    monkeypatch.setenv("ERRBUDGET_PROBE", "kept")
    env = cluster_env()
    assert {name: env[name] for name in BLAS_THREAD_VARIABLES} == dict.fromkeys(BLAS_THREAD_VARIABLES, "1")
    assert env["ERRBUDGET_PROBE"] == "kept"


def test_map_runs_on_both_workers(shared_cluster):
    cluster = shared_cluster
    with cluster.client() as client:
        results = client.gather(client.map(_sleep_pid, range(N_TASKS), pure=False))
    assert [r[0] for r in results] == list(range(N_TASKS))
    # 40 tasks of 0.1 s on two single-thread workers: both take part, and nothing ran in this process
    assert {r[1] for r in results} == {p.pid for p in cluster.workers}


def test_killed_worker_mid_map_still_completes(cluster):
    from distributed import as_completed

    victim, survivor = cluster.workers[0].pid, cluster.workers[1].pid
    with cluster.client() as client:
        futures = client.map(_sleep_pid, range(N_TASKS), pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        before, after = {}, {}
        done_at_kill = None
        for fut in as_completed(futures, loop=client.loop):
            value = fut.result()
            (after if done_at_kill is not None else before)[index[fut.key]] = value
            if done_at_kill is None and len(before) == KILL_AFTER:
                done_at_kill = sum(f.done() for f in futures)
                assert cluster.kill_worker(0) == victim
                assert cluster.workers[0].poll() is not None  # the process is gone, not restarted
                cluster.wait_for_worker_count(1)
        final = client.gather(futures)
    assert done_at_kill is not None and done_at_kill < N_TASKS  # the kill really was mid-map
    assert victim in {pid for _, pid in before.values()}  # the killed worker had done some of the work
    assert len(before) + len(after) == N_TASKS
    assert all(v == (i, v[1]) for i, v in {**before, **after}.items())
    # every result that arrived after the kill came from the survivor; and the results the victim held
    # were recomputed there too (the client still wanted them), so a final gather sees the survivor only
    assert {pid for _, pid in after.values()} == {survivor}
    assert final == [(i, survivor) for i in range(N_TASKS)]
    assert list(cluster.worker_info()) and {w["pid"] for w in cluster.worker_info().values()} == {survivor}


def test_unreachable_scheduler_raises_without_hanging():
    require_dask()
    from distributed import Client

    address = unreachable_address()
    # the call returns (it does not hang: the 3 s timeout ends it; measured 3.0 s), with an error naming the address
    with pytest.raises((OSError, TimeoutError), match=address.split("//")[1]):
        Client(address, timeout="3s", set_as_default=False)


def test_close_leaves_no_process_behind_even_after_an_error():
    require_dask()
    c = Cluster(n_workers=2)
    with pytest.raises(RuntimeError, match="the test failed"):
        with c:
            with c.client() as client:
                assert client.submit(_sleep_pid, 0, pure=False).result()[0] == 0
            pids = c.processes()
            running = c.leftover_processes()
            raise RuntimeError("the test failed")
    assert len(pids) >= 3 and {pid for pid, _ in running} == set(pids)
    assert [pid for pid in pids if _alive(pid)] == []
    assert c.leftover_processes() == []
    assert all(p.returncode is not None for p in [c.scheduler, *c.workers])
    assert not c.directory.exists()


@pytest.mark.parametrize("where", ["scheduler", "worker"])
def test_start_failure_reports_the_process_output(where):
    require_dask()
    args = {f"{where}_args": ["--no-such-option"]}
    c = Cluster(n_workers=1, timeout=30, **args)
    with pytest.raises(ClusterError, match=f"(?s){where}.*No such option '--no-such-option'"):
        c.start()
    assert c.leftover_processes() == []


def test_missing_dask_skips_or_fails_under_ci(monkeypatch):
    monkeypatch.setenv("ERRBUDGET_DASK", "/nonexistent/dask")
    with pytest.raises(DaskMissing, match="ERRBUDGET_DASK=/nonexistent/dask"):
        find_dask()
    monkeypatch.delenv("CI", raising=False)
    with pytest.raises(pytest.skip.Exception, match="no dask command"):
        require_dask()
    monkeypatch.setenv("CI", "True")
    with pytest.raises(pytest.fail.Exception, match="CI=true and dask is missing"):
        require_dask()


# ------------------------------------------------------------------------------------ who can reach a scheduler
# (docs/security.rst, "Who can reach the sweep's scheduler"): the local cluster of errbudget sweep / paper all is
# mutual TLS with credentials made for it in memory; --scheduler takes a real cluster's certificate files.
SMALL_BUDGET = """
[sweep]
task = "budget"
seed = 3
[[axis]]
key = "array.l"
values = [0.5, 1.0, 2.0]
[[axis]]
key = "motion.w"
values = [0.5, 1.0]
"""


def _refused(result, kinds=("OSError",)):
    """Whether an attempt of :func:`_cluster.as_another_user` was refused with an error of one of ``kinds``
    (its class or a base of it): a connection error, not e.g. an ImportError of the child."""
    return result["outcome"] == "refused" and any(k in result["mro"] for k in kinds)


def _attempt_here(address, security):
    """Connect from this process and run ``os.getuid`` on a worker: its value, or the exception raised."""
    from distributed import Client

    try:
        with Client(address, security=security, timeout="5s", set_as_default=False) as c:
            return c.submit(os.getuid, pure=False).result(timeout=30)
    except Exception as exc:  # noqa: BLE001 - the refusal is the result
        return exc


def test_the_sweeps_local_cluster_accepts_only_its_own_tls_credential():
    """Never skipped: sweeps.local_cluster listens on tls:// only, with a credential made for it; a plain tcp://
    client, a TLS client without a certificate and one with another temporary credential are all refused."""
    from distributed.security import Security

    from errbudget import sweeps

    with sweeps.local_cluster(1) as lc:
        address = lc.scheduler_address
        assert address.startswith("tls://127.0.0.1:")
        assert lc.security.require_encryption and "BEGIN CERTIFICATE" in lc.security.tls_ca_file
        # the workers are separate processes, also on tls://
        with __import__("distributed").Client(lc, security=lc.security, set_as_default=False) as c:
            pids = c.run(os.getpid)
            assert all(a.startswith("tls://127.0.0.1:") for a in pids) and os.getpid() not in pids.values()
        assert _attempt_here(address, lc.security) == os.getuid()  # the control: the owner's credential works
        plain = _attempt_here("tcp://" + address[len("tls://"):], None)
        assert isinstance(plain, OSError), plain  # the server resets a connection that is not TLS
        no_cert = _attempt_here(address, Security(require_encryption=True))
        assert isinstance(no_cert, (OSError, TypeError)), no_cert  # distributed: "TLS expects a `ssl_context`"
        other = _attempt_here(address, Security.temporary())
        assert isinstance(other, OSError) and "TLS" in str(other), other  # the handshake fails


def _http_ports(dask_server):
    """The ports of a Dask server's HTTP server (run on the scheduler or a worker)."""
    return [sock.getsockname()[1] for sock in dask_server.http_server._sockets.values()]


def _http_get(port, path):
    """(status, body) of ``GET http://127.0.0.1:port/path``."""
    import urllib.error
    import urllib.request

    try:
        with urllib.request.urlopen(f"http://127.0.0.1:{port}{path}", timeout=10) as f:
            return f.status, f.read()
    except urllib.error.HTTPError as exc:
        return exc.code, b""


def test_the_sweeps_local_cluster_serves_no_http_pages():
    """Dask's scheduler serves plain, unauthenticated HTTP pages beside its TLS port (on 8787 even without a
    dashboard: workers, logs, task errors, call stacks), its workers metrics: the local cluster turns them off.
    And with port 8787 taken, no "Port 8787 is already in use" warning (it broke one-line CLI output)."""
    import socket
    import warnings

    from distributed import Client

    from errbudget import sweeps

    held = socket.socket()
    try:
        held.bind(("127.0.0.1", 8787))
        held.listen()
    except OSError:  # someone else's: taken all the same
        pass
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            lc = sweeps.local_cluster(1)
    finally:
        held.close()
    with lc, Client(lc, security=lc.security, set_as_default=False) as c:
        assert not [w for w in caught if "8787" in str(w.message)], [str(w.message) for w in caught]
        def worker_ports(dask_worker):  # nested: cloudpickle sends it by value
            return [sock.getsockname()[1] for sock in dask_worker.http_server._sockets.values()]

        ports = {"scheduler": _http_ports(lc.scheduler)}
        ports.update(c.run(worker_ports))
        assert len(ports) == 2 and all(ports.values()), ports
        for who, ps in ports.items():
            for port in ps:
                for path in ("/health", "/info/main/workers.html", "/info/main/logs.html", "/json/counts.json",
                             "/metrics", "/statics/"):
                    assert _http_get(port, path)[0] == 404, (who, path)
                status, body = _http_get(port, "/sitemap.json")  # the index of the pages: only itself
                assert status == 200 and json.loads(body) == {"paths": ["/sitemap.json"]}, (who, body)


def _require_other_uid():
    """Skip (fail under CI=true: .ci/run runs as root on Linux) where a process cannot change its uid."""
    import sys

    from _cluster import _in_ci

    why = None
    if not sys.platform.startswith("linux"):
        why = f"changing a process's uid is tested on Linux only (this is {sys.platform})"
    elif os.geteuid() != 0:
        why = f"only root can start a process under another uid (euid {os.geteuid()})"
    if why is None:
        return
    if _in_ci():
        pytest.fail(f"CI=true: {why}", pytrace=False)
    pytest.skip(why)


def test_another_user_cannot_run_code_on_the_sweeps_cluster():
    """A process under uid 65534 (nobody) tries to run os.getuid on the workers of sweeps.local_cluster: every
    attempt without the cluster's credential is refused. Controls: the same child runs code (as the cluster's uid)
    on a Dask cluster without security, and on the TLS cluster when it is handed the credential."""
    from distributed import LocalCluster

    from _cluster import OTHER_UID, as_another_user

    from errbudget import sweeps

    _require_other_uid()
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
                      host="127.0.0.1", silence_logs=40) as unsecured:  # Dask's default: what the sweep had
        r = as_another_user(unsecured.scheduler_address)
    assert r["ids"] == {"uid": OTHER_UID, "euid": OTHER_UID, "gid": OTHER_UID, "groups": [],
                        "regained_root": False}, r
    assert r["tcp"] == {"outcome": "ran", "value": os.getuid()}, r  # the threat: code run as the cluster's user

    with sweeps.local_cluster(1) as lc:
        sec = lc.security
        refused = as_another_user(lc.scheduler_address)
        given = as_another_user(lc.scheduler_address, credentials={
            "tls_ca_file": sec.tls_ca_file, "tls_client_cert": sec.tls_client_cert,
            "tls_client_key": sec.tls_client_key}, only=["tls_given_credential"])  # the refusals: just above
    assert refused["ids"]["uid"] == OTHER_UID and not refused["ids"]["regained_root"], refused
    assert _refused(refused["tcp"]), refused
    assert _refused(refused["tls_without_certificate"], ("OSError", "TypeError")), refused
    assert _refused(refused["tls_other_credential"]), refused
    assert refused["raw_tls"]["outcome"] == "refused", refused  # the server sends nothing back, or an alert
    assert given["ids"]["uid"] == OTHER_UID, given
    assert given["tls_given_credential"] == {"outcome": "ran", "value": os.getuid()}, given


@pytest.fixture(scope="module")
def tls_cluster():
    """A real cluster on tls:// with certificate files of its own (scheduler and 2 workers as processes)."""
    require_dask()
    with Cluster(n_workers=2, tls=True) as c:
        yield c


def _sweep_cli(tmp_path, name, *extra):
    from click.testing import CliRunner

    from errbudget.cli import main

    spec = tmp_path / "s.toml"
    if not spec.exists():
        spec.write_text(SMALL_BUDGET)
    return CliRunner().invoke(main, ["sweep", str(spec), "--out", str(tmp_path / name), "--no-progress", *extra])


def _tls_options(files):
    return ["--tls-ca-file", str(files.ca_file), "--tls-cert", str(files.cert), "--tls-key", str(files.key)]


def test_sweep_through_scheduler_on_a_tls_cluster_with_its_certificate_files(tls_cluster, tmp_path):
    import xarray as xr

    from errbudget.sweeps import sweep

    assert tls_cluster.address.startswith("tls://127.0.0.1:")
    r = _sweep_cli(tmp_path, "tls.nc", "--scheduler", tls_cluster.address, *_tls_options(tls_cluster.tls_files))
    assert r.exit_code == 0, r.output
    assert "Warning" not in r.output, r.output
    local = sweep(tmp_path / "s.toml", tmp_path / "local.nc", n_workers=1, progress=False)
    with xr.open_dataset(tmp_path / "tls.nc", engine="h5netcdf") as ds:
        ds = ds.load()
    assert set(ds.data_vars) == set(local.data_vars) and (ds["error"].values == "").all()
    assert all(np.array_equal(ds[v].values, local[v].values, equal_nan=True) for v in ds.data_vars if v != "error")


def test_a_tls_scheduler_refuses_a_sweep_without_its_credentials(tls_cluster, tmp_path):
    from _cluster import write_tls_files

    address = tls_cluster.address
    r = _sweep_cli(tmp_path, "a.nc", "--scheduler", address)  # no certificate at all
    assert r.exit_code == 2 and r.output.startswith("Error: option --scheduler:"), r.output
    assert "--tls-ca-file" in r.output and r.output.count("\n") == 1, r.output
    other = write_tls_files(tmp_path / "other")  # a credential the cluster's CA did not sign
    r = _sweep_cli(tmp_path, "b.nc", "--scheduler", address, *_tls_options(other))
    assert r.exit_code == 2 and r.output.startswith("Error: option --scheduler:") and "TLS" in r.output, r.output
    r = _sweep_cli(tmp_path, "c.nc", "--scheduler", "tcp://" + address[len("tls://"):])  # not TLS: reset
    assert r.exit_code == 2 and r.output.startswith("Error: option --scheduler:"), r.output
    assert not any((tmp_path / n).exists() for n in ("a.nc", "b.nc", "c.nc"))


def test_run_plans_takes_the_security_of_a_tls_scheduler(tls_cluster):
    from errbudget.experiments.plan import Call, Plan
    from errbudget.sweeps import run_plans

    plan = Plan("pids", [Call(os.getpid) for _ in range(4)], assemble=list)
    out = run_plans({"p": plan}, scheduler=tls_cluster.address, security=tls_cluster.security, progress=False)
    assert set(out["p"]) <= {p.pid for p in tls_cluster.workers} and len(out["p"]) == 4
    with pytest.raises(ValueError, match="^scheduler: .*tls"):
        run_plans({"p": plan}, scheduler=tls_cluster.address, progress=False)


def test_an_unencrypted_scheduler_still_runs_with_a_warning(shared_cluster, tmp_path):
    """A tcp:// scheduler with no security (a trusted cluster of the user's own): the sweep runs, and says once
    that anyone who can reach that port can run code on its workers."""
    from errbudget.sweeps import UnsecuredSchedulerWarning, sweep

    (tmp_path / "s.toml").write_text(SMALL_BUDGET)
    with pytest.warns(UnsecuredSchedulerWarning, match="neither encrypted nor authenticated") as rec:
        ds = sweep(tmp_path / "s.toml", tmp_path / "api.nc", scheduler=shared_cluster.address, progress=False)
    assert len([w for w in rec if w.category is UnsecuredSchedulerWarning]) == 1
    assert (ds["error"].values == "").all()
    r = _sweep_cli(tmp_path, "cli.nc", "--scheduler", shared_cluster.address)
    assert r.exit_code == 0, r.output
    assert sum(ln.startswith("Warning: scheduler ") and "neither encrypted" in ln for ln in r.output.splitlines()) == 1


def test_tls_options_need_a_scheduler(tmp_path):
    from click.testing import CliRunner

    from _cluster import write_tls_files

    from errbudget.cli import main

    files = write_tls_files(tmp_path / "tls")
    r = _sweep_cli(tmp_path, "a.nc", *_tls_options(files))
    assert r.exit_code == 2 and r.output.startswith("Error: option --tls-ca-file:") and "--scheduler" in r.output
    r = _sweep_cli(tmp_path, "b.nc", "--scheduler", "tls://127.0.0.1:1", "--tls-key", str(files.key))
    assert r.exit_code == 2 and r.output.startswith("Error: option --tls-key:") and "--tls-cert" in r.output
    bad = tmp_path / "bad.pem"
    bad.write_text("not a certificate\n")
    r = _sweep_cli(tmp_path, "c.nc", "--scheduler", "tls://127.0.0.1:1", "--tls-ca-file", str(bad),
                   "--tls-cert", str(files.cert), "--tls-key", str(files.key))
    assert r.exit_code == 2 and r.output.startswith("Error: option --tls-ca-file:"), r.output
    assert r.output.count("\n") == 1, r.output
    for extra in (_tls_options(files), ["--serial", "--scheduler", "tls://127.0.0.1:1", *_tls_options(files)]):
        r = CliRunner().invoke(main, ["paper", "all", "--quick", "--out", str(tmp_path / "p"), "--no-progress",
                                      *extra])
        assert r.exit_code == 2 and r.output.startswith("Error: option --"), r.output
        assert r.output.count("\n") == 1, r.output
    assert not (tmp_path / "p").exists() or not any((tmp_path / "p").iterdir())
