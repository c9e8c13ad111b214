"""A real Dask cluster on 127.0.0.1 (tests/_cluster.py): separate processes, work spread over them, a worker
killed mid-map, an unreachable scheduler, and nothing left running afterwards.

Skipped without the ``dask`` command (failed instead under ``CI=true``).
"""
from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from _cluster import Cluster, ClusterError, DaskMissing, cluster, find_dask, require_dask, unreachable_address  # noqa: F401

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


def test_scheduler_and_workers_are_separate_processes(cluster):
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


def test_map_runs_on_both_workers(cluster):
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
        for fut in as_completed(futures):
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
        Client(address, timeout="3s")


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
