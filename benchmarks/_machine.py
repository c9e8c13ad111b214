"""Machine facts printed by every benchmark, so that a noisy run can be recognised."""
import os
import platform

import numpy as np


def usable_cores():
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def machine_facts(note=""):
    """Lines describing the machine, the libraries and the thread settings."""
    import numba
    import scipy

    import errbudget as eb

    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), "?")
    except OSError:
        cpu = platform.processor() or "?"
    load = " ".join(f"{x:.2f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "?"
    threads = " ".join(f"{v}={os.environ.get(v, '-')}" for v in
                       ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"))
    return [
        f"python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}, "
        f"scipy {scipy.__version__}, errbudget {eb.__version__}",
        f"cpu: {cpu}; cores: {os.cpu_count()} (usable {usable_cores()}); load average: {load}",
        f"threads: {threads} (numba.config.NUMBA_NUM_THREADS={numba.config.NUMBA_NUM_THREADS}){note}",
    ]


def child_peak(code, timeout=3600):
    """Run ``code`` in a fresh interpreter; return (its JSON line, its peak RSS in bytes).

    The peak is ``VmHWM`` read by the child itself from ``/proc/self/status`` after the
    code ran: the child's own high-water mark, nothing of this process counted. The
    code must print one JSON object as its last line of output.
    """
    import json
    import subprocess
    import sys

    tail = ("\nimport json as _j\n"
            "_h = [int(l.split()[1]) * 1024 for l in open('/proc/self/status') if l.startswith('VmHWM:')]\n"
            "print(_j.dumps({'vmhwm': _h[0] if _h else None}))\n")
    p = subprocess.run([sys.executable, "-c", code + tail], stdout=subprocess.PIPE, text=True, timeout=timeout)
    if p.returncode != 0:
        raise RuntimeError(f"child exited with {p.returncode}")
    lines = p.stdout.strip().splitlines()
    return json.loads(lines[-2]), json.loads(lines[-1])["vmhwm"]


def best(fn, repeat=3):
    """The shortest wall time of ``repeat`` calls of ``fn``, s."""
    import time

    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return min(out)
