"""
A sweep on a local cluster and on a given scheduler
===================================================

A sweep evaluates one task (``budget``, ``datasheet``, ``ensemble``, ``simulate``, ...) over a
grid of configuration keys, on a Dask cluster, into one labelled xarray Dataset (NetCDF or
Zarr). The numbers do not depend on the number of workers: each point's random streams come
from the sweep's seed and the point itself. Here the Monte-Carlo error of the paper's array
against the separation ``l`` and the rate ``|omega|`` (the paper's Fig. 4a law).

Dask starts its workers as new processes that import the main module, so a script that makes a
cluster runs it under ``if __name__ == "__main__":``.
"""
from pathlib import Path
import tempfile

import numpy as np

import errbudget as eb
from errbudget.sweeps import local_cluster, sweep_from_dict

spec = sweep_from_dict({
    "sweep": {"task": "ensemble", "seed": 0},
    "task": {"members": 500},
    "axis": [{"key": "array.l", "values": [0.25, 0.5, 1.0]}, {"key": "motion.w", "values": [0.5, 1.0, 2.0]}],
})
tmp = Path(tempfile.mkdtemp())

# %%
# On a local cluster
# ------------------
# ``eb.sweep`` starts one worker process per core by default (here two).
if __name__ == "__main__":
    ds = eb.sweep(spec, tmp / "local.nc", n_workers=2, progress=False)
    print(ds)

# %%
# On a given scheduler
# --------------------
# A scheduler started elsewhere (``dask scheduler`` and ``dask worker`` processes, or a cluster
# manager): pass its address and the credentials of its TLS (``security=``, a
# ``distributed.security.Security``; on the command line ``--tls-ca-file``, ``--tls-cert``,
# ``--tls-key``). Here one is started for the example: errbudget's local cluster, whose
# ``security`` is the temporary credential made for it (a ``tls://`` scheduler without one is
# refused before any work; see the Security model page).
if __name__ == "__main__":
    with local_cluster(n_workers=2) as cluster:
        ds2 = eb.sweep(spec, tmp / "remote.nc", scheduler=cluster.scheduler_address, security=cluster.security,
                       progress=False)
    print("the same numbers on both:", bool(np.array_equal(ds["rms_error"].values, ds2["rms_error"].values)))

# %%
# The error against l |omega|: the paper's law, error proportional to 1/(l |omega|).
import matplotlib.pyplot as plt

if __name__ == "__main__":
    fig, ax = plt.subplots(figsize=(6, 4))
    for w in ds["motion_w"].values:
        err = ds["mean_error_norm"].sel(motion_w=w)
        ax.loglog(ds["array_l"].values * w, err.values, "o-", label=f"|omega| = {w:g} rad/s")
    ax.set_xlabel("l |omega| (m rad/s)")
    ax.set_ylabel("mean ||omega_hat - omega|| (rad/s)")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
