"""Speed of the sweep engine (errbudget.sweeps on dask.distributed), as ratios in one run.

- Speed-up: a 200-point ensemble sweep on a local cluster of 2 worker processes against 1
  (goal >= 1.7x on 2 cores). The clusters are started and every worker warmed (one point
  run on each: imports, numba and CasADi functions loaded, about 1-2 s a worker) before
  the clock (``client=``), so the ratio is the engine's, not the start-up's (printed apart).
- Overhead: points of about 1 s each (ensembles of ``--slow-members`` members), through
  the engine on 1 worker against the bare calls of ``run_point`` in a fresh process with
  the workers' environment (one thread), both warmed by one point in the thread that runs
  the others (goal: < 10 %). Both include the per-point work (configuration, task, result); the
  engine adds scheduling, serialisation and the atomic per-point store.
- Same seed, same numbers: the 1- and 2-worker results are compared bit for bit.
- TLS: the local cluster's mutual TLS (``local_cluster``) against the same cluster on plain
  ``tcp://`` without security (Dask's default, what the sweep had before), on 2 workers:
  ``--tls-tiny-points`` budget points of about 2 ms (the engine's own per-point cost,
  absolute) and ``--tls-points`` points of the speed-up sweep (``--members``, tens of ms
  each: a per-point cost weighs 20 times more there than at 1 s; goal: per-point overhead
  < 5 %). ``--tls-repeats`` rounds alternating which side goes first, each cluster started
  and warmed outside the clock; best of the rounds per side, in wall time and in CPU time
  (this process, i.e. client and scheduler, and the workers: less sensitive to the other
  load of a shared machine).

Usage: ``python benchmarks/bench_sweep.py [--points 200] [--members 16000] [--slow-points 10]
[--slow-members 200000] [--tls-points 100] [--tls-tiny-points 300] [--tls-repeats 5]``.
"""
import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from _machine import machine_facts  # noqa: E402


def _spec(tmp, points, members, name, task="ensemble"):
    options = "" if members is None else f"[task]\nmembers = {members}\n"
    text = f"""
[sweep]
task = "{task}"
seed = 0
{options}[[axis]]
key = "motion.w"
values = {[float(x) for x in np.round(np.geomspace(0.1, 10.0, points), 12)]}
"""
    p = Path(tmp) / name
    p.write_text(text)
    return p


def _warm(client, doc):
    """One point on every worker, as a task: imports, numba and CasADi functions loaded in the thread that runs
    the points (``client.run`` runs in the worker's event-loop thread and leaves the task thread cold)."""
    from errbudget.sweeps import run_point

    for addr in client.scheduler_info()["workers"]:
        client.submit(run_point, doc, 0, pure=False, workers=[addr], allow_other_workers=False).result()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--points", type=int, default=200)
    ap.add_argument("--members", type=int, default=16000, help="ensemble members per point of the speed-up sweep "
                    "(tens of ms a point)")
    ap.add_argument("--slow-points", type=int, default=10)
    ap.add_argument("--slow-members", type=int, default=200000, help="members per point of about 1 s")
    ap.add_argument("--tls-points", type=int, default=100, help="ensemble points of the TLS / plain comparison")
    ap.add_argument("--tls-tiny-points", type=int, default=300, help="budget points (engine-bound) of the TLS / "
                    "plain comparison")
    ap.add_argument("--tls-repeats", type=int, default=5, help="rounds of the TLS / plain comparison")
    args = ap.parse_args()
    from distributed import Client

    from errbudget.sweeps import WORKER_ENV, _document_of, load_sweep, local_cluster, sweep

    print("bench_sweep: the sweep engine on dask.distributed")
    for line in machine_facts():
        print("  " + line)
    with tempfile.TemporaryDirectory() as tmp:
        spec = load_sweep(_spec(tmp, args.points, args.members, "fast.toml"))
        results, times = {}, {}
        for n in (1, 2):
            t = time.perf_counter()
            cluster = local_cluster(n)
            client = Client(cluster)
            doc0 = {"data": _document_of(spec), "source": None}
            _warm(client, doc0)
            start = time.perf_counter() - t
            t = time.perf_counter()
            results[n] = sweep(spec, Path(tmp) / f"fast{n}.nc", client=client, progress=False)
            times[n] = time.perf_counter() - t
            client.close()
            cluster.close()
            print(f"  {args.points} points x {args.members} members on {n} worker(s): {times[n]:.2f} s "
                  f"(cluster start and warm-up of every worker {start:.2f} s, not counted)")
        same = all(np.array_equal(results[1][v].values, results[2][v].values, equal_nan=True)
                   for v in results[1].data_vars if v != "error")
        print(f"  speed-up 2 workers / 1: {times[1] / times[2]:.2f}x (goal >= 1.7); bit-identical: {same}")

        slow_path = _spec(tmp, args.slow_points, args.slow_members, "slow.toml")
        slow = load_sweep(slow_path)
        doc = {"data": _document_of(slow), "source": None}
        # the bare calls in a fresh process with the workers' environment (one thread), warmed by point 0 as the
        # worker is: the same process state on both sides
        code = ("import json, sys, time; from errbudget.sweeps import load_sweep, run_point, _document_of; "
                f"s = load_sweep({str(slow_path)!r}); d = {{'data': _document_of(s), 'source': None}}; "
                "run_point(d, 0); t = time.perf_counter(); "
                f"[run_point(d, i) for i in range({args.slow_points})]; print(time.perf_counter() - t)")
        import subprocess
        import sys

        bare = float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                                    env={**os.environ, **WORKER_ENV}).stdout.split()[-1])
        cluster = local_cluster(1)
        client = Client(cluster)
        _warm(client, doc)  # the worker warm too
        t = time.perf_counter()
        sweep(slow, Path(tmp) / "slow.nc", client=client, progress=False)
        engine = time.perf_counter() - t
        client.close()
        cluster.close()
        per = bare / args.slow_points
        print(f"  {args.slow_points} points of {per:.2f} s: bare calls {bare:.2f} s, engine on 1 worker "
              f"{engine:.2f} s: overhead {100 * (engine / bare - 1):+.1f} % (goal < 10 %), "
              f"{(engine - bare) / args.slow_points * 1e3:.0f} ms per point")

        for label, task, points, members in (
                ("engine-bound points (budget task, ~2 ms each)", "budget", args.tls_tiny_points, None),
                (f"ensemble points of {args.members} members", "ensemble", args.tls_points, args.members)):
            tls_spec = load_sweep(_spec(tmp, points, members, f"tls-{task}.toml", task))
            best, each, cpu = _tls_rounds(tls_spec, args.tls_repeats, tmp, task)
            ratio = best["tls"] / best["plain"]
            print(f"  TLS against plain tcp://, {points} {label} on 2 workers, best of {args.tls_repeats} "
                  f"alternating rounds: plain {best['plain']:.2f} s ({each['plain']}), TLS {best['tls']:.2f} s "
                  f"({each['tls']})")
            print(f"    per point: plain {best['plain'] / points * 1e3:.2f} ms, TLS {best['tls'] / points * 1e3:.2f} ms "
                  f"(wall / points); ratio TLS/plain {ratio:.3f}: per-point overhead of TLS {100 * (ratio - 1):+.1f} %"
                  f"{' (goal < 5 %)' if task == 'ensemble' else ''}, "
                  f"{(best['tls'] - best['plain']) / points * 1e3:+.2f} ms per point")
            # CPU time (less sensitive to other load than wall time): this process (client and scheduler) and the
            # two workers (compute included), best of the rounds
            print(f"    CPU per point: client+scheduler plain {cpu['plain'][0] / points * 1e3:.2f} ms, TLS "
                  f"{cpu['tls'][0] / points * 1e3:.2f} ms; workers plain {cpu['plain'][1] / points * 1e3:.2f} ms, TLS "
                  f"{cpu['tls'][1] / points * 1e3:.2f} ms; total TLS/plain "
                  f"{sum(cpu['tls']) / sum(cpu['plain']):.3f}")


def _tls_rounds(spec, repeats, tmp, tag):
    """Best wall time (s) of the sweep on 2 workers, TLS (``local_cluster``) and plain ``tcp://`` (the same
    cluster without security), over ``repeats`` rounds alternating which side goes first; and each side's times."""
    from distributed import Client

    from errbudget.sweeps import _document_of, _local_cluster, local_cluster, sweep

    doc = {"data": _document_of(spec), "source": None}
    runs = {"tls": [], "plain": []}
    cpu = {"tls": [], "plain": []}
    for r in range(repeats):
        for side in (("plain", "tls") if r % 2 == 0 else ("tls", "plain")):
            cluster = local_cluster(2) if side == "tls" else _local_cluster(2, None)
            assert cluster.scheduler_address.startswith("tls://" if side == "tls" else "tcp://")
            client = Client(cluster)
            _warm(client, doc)
            c0, w0 = time.process_time(), sum(client.run(time.process_time).values())
            t = time.perf_counter()
            sweep(spec, Path(tmp) / f"tls-{tag}-{side}-{r}.nc", client=client, progress=False)
            runs[side].append(time.perf_counter() - t)
            cpu[side].append((time.process_time() - c0, sum(client.run(time.process_time).values()) - w0))
            client.close()
            cluster.close()
    best = {k: min(v) for k, v in runs.items()}
    best_cpu = {k: (min(c for c, _ in v), min(w for _, w in v)) for k, v in cpu.items()}
    return best, {k: " ".join(f"{x:.2f}" for x in v) for k, v in runs.items()}, best_cpu


if __name__ == "__main__":
    main()
