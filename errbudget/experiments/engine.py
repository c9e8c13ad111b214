"""The Dask engine: the calls of plans (:mod:`errbudget.experiments.plan`) on a cluster, and the cluster itself.

:func:`run_plans` and :class:`PlanBatch` submit the calls of several plans at once
(``errbudget paper all``) and assemble each plan's record, the same bit for bit as
:meth:`Plan.run <errbudget.experiments.plan.Plan.run>`; :func:`errbudget.sweeps.sweep`
sends its points through the same :func:`connect`. The cluster is a local one of
single-threaded worker processes, reachable only over TLS with credentials made for it
(:func:`local_cluster`), or a scheduler given by address, reached with a
``distributed.security.Security`` (:func:`scheduler_security` checks it before
connecting), or a client given.
"""
from __future__ import annotations

import os
from ..errors import InputError, InputTypeError, UnsecuredSchedulerWarning, kind_name


__all__ = ["CONNECT_TIMEOUT", "WORKER_ENV", "PlanBatch", "UnsecuredSchedulerWarning", "connect", "local_cluster",
           "local_cluster_with", "refuse_lone_security", "run_plans", "scheduler_security"]

#: seconds to wait for a scheduler given by address
CONNECT_TIMEOUT = 10.0
#: the environment of the local cluster's workers, set before each worker process starts (Dask's
#: ``distributed.nanny.pre-spawn-environ``; its ``env=`` comes after the C libraries have read theirs): one
#: thread each (numba, BLAS), the cores go to the processes; and glibc's malloc keeping freed memory for reuse.
#: Dask's own pre-spawn ``MALLOC_TRIM_THRESHOLD_=65536`` (to give memory back to the system) also fixes malloc's
#: mmap threshold at 128 KiB, so that every numpy temporary above it is a fresh mapping whose pages fault in at
#: first touch: 0.93 million page faults and 1.9 s of system time in one 8e6-sample run of Fig. 3a, against 700
#: and 0.5 s here, where arrays up to 32 MiB (glibc's largest threshold) come from the heap and up to 1 GiB of
#: freed memory is kept.
WORKER_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
              "MALLOC_TRIM_THRESHOLD_": str(1 << 30), "MALLOC_MMAP_THRESHOLD_": str(1 << 25)}




#: the address schemes of :mod:`distributed` that are encrypted (TLS)
_ENCRYPTED_SCHEMES = ("tls", "wss")


def scheduler_security(scheduler, security):
    """The :class:`distributed.security.Security` to reach ``scheduler`` with, checked before connecting.

    Parameters
    ----------
    scheduler : str
        The scheduler's address (``tls://host:port`` or ``tcp://host:port``).
    security : distributed.security.Security or None
        None: Dask's configuration (``distributed.comm.tls.*``).

    Returns
    -------
    tuple
        ``(security, encrypted)``: the Security, and whether the address is encrypted.

    Raises
    ------
    TypeError
        ``security`` not a Security, ``scheduler`` not a string.
    ValueError
        ``scheduler`` not an address, ``tls://`` without a CA and a client certificate,
        not encrypted although ``security`` requires it; ``security``: its files cannot
        be read.
    """
    from distributed.comm.addressing import parse_address
    from distributed.security import Security

    if security is None:
        security = Security()  # Dask's configuration: distributed.comm.tls.*, DASK_DISTRIBUTED__COMM__TLS__...
    elif not isinstance(security, Security):
        raise InputTypeError("security", "expected a distributed.security.Security or None, got "
                        f"{type(security).__name__}")
    if not isinstance(scheduler, str):
        raise InputTypeError("scheduler", f"expected an address string, got {type(scheduler).__name__}")
    try:
        scheme = parse_address(scheduler)[0]
    except ValueError as exc:
        raise InputError("scheduler", f"not a scheduler address: {scheduler!r} ({exc})") from None
    encrypted = scheme in _ENCRYPTED_SCHEMES
    if encrypted and not (security.tls_ca_file and security.tls_client_cert):
        raise InputError("scheduler", f"{scheduler!r} is {scheme}://: it needs the cluster's CA and a client "
                         "certificate it signed (security=; on the command line --tls-ca-file, --tls-cert, "
                         "--tls-key; or Dask's configuration distributed.comm.tls.ca-file, .client.cert, .client.key)")
    if not encrypted and security.require_encryption:
        raise InputError("scheduler", f"{scheduler!r} is {scheme}://, not encrypted, and the security "
                         "configuration requires encryption: give the scheduler's tls:// address")
    if encrypted:  # the files are read here, so that a bad one is named, not reported as an unreachable scheduler
        _check_tls_files(security)
    return security, encrypted


def _check_tls_files(security):
    """Load the CA, then the client's certificate and key, of ``security``; a ValueError naming the bad one."""
    import ssl

    ca = security.tls_ca_file
    try:
        ssl.create_default_context(**({"cadata": ca} if "\n" in ca else {"cafile": ca}))
    except (OSError, ValueError) as exc:  # ssl.SSLError is an OSError
        raise InputError("security.tls_ca_file", f"{_shown(ca)}: not a readable PEM CA certificate "
                         f"({_detail(exc)})") from None
    try:
        security.get_connection_args("client")
    except (OSError, ValueError) as exc:
        key = security.tls_client_key
        key = "no key file: the key in the certificate's" if key is None else f"key {_shown(key)}"
        raise InputError("security.tls_client_cert", f"{_shown(security.tls_client_cert)} ({key}): not a readable "
                         f"PEM certificate and its private key ({_detail(exc)})") from None


def _detail(exc):
    return f"{kind_name(exc)}: {' '.join(str(exc).split())[:200]}"


def _shown(value):
    """A TLS setting for a message: a path as given, PEM text as such (never its content)."""
    if value is None:
        return "none"
    return "(in memory)" if "\n" in value else repr(value)


def refuse_lone_security(client, scheduler, security):
    """Refuse ``security`` unless it goes with a scheduler given by address (and no client).

    Parameters
    ----------
    client : distributed.Client or None
    scheduler : str or None
    security : distributed.security.Security or None

    Raises
    ------
    ValueError
        ``security`` given without ``scheduler``, or with ``client``.
    """
    if security is not None and (scheduler is None or client is not None):
        raise InputError("security", "applies to a scheduler given by address only (the local cluster makes "
                         "its own credentials; a client= has its own)")


def connect(client, scheduler, n_workers, security=None):
    """(client, owned): the given client, one connected to ``scheduler``, or a new local cluster.

    The local cluster is TLS-only with credentials of its own (:func:`local_cluster`); ``scheduler`` is reached
    with ``security`` (default: Dask's configuration), and with an :class:`UnsecuredSchedulerWarning` when its
    address is not encrypted.

    Parameters
    ----------
    client : distributed.Client or None
        Used as it is (not owned).
    scheduler : str or None
        Else connect to this address within :data:`CONNECT_TIMEOUT` seconds.
    n_workers : int or None
        Else a new :func:`local_cluster` of this many workers (default: one per usable core).
    security : distributed.security.Security, optional
        For ``scheduler`` only (:func:`scheduler_security`).

    Returns
    -------
    tuple
        ``(client, owned)``: ``owned`` when the client (and its cluster) was made here, to be closed by the caller.

    Raises
    ------
    ValueError
        As :func:`scheduler_security`; ``scheduler`` unreachable or refusing the credentials.
    """
    import warnings

    from distributed import Client

    refuse_lone_security(client, scheduler, security)
    if client is not None:
        return client, False
    if scheduler is not None:
        security, encrypted = scheduler_security(scheduler, security)
        try:
            c = Client(scheduler, security=security, timeout=f"{CONNECT_TIMEOUT}s", set_as_default=False)
        except (OSError, TimeoutError) as exc:
            detail = " ".join(str(exc).split())[:200]
            if encrypted and "TLS" in detail:
                raise InputError("scheduler", f"{scheduler!r} refused the TLS credentials, or they do not match "
                                 f"its certificate ({type(exc).__name__}: {detail})") from None
            hint = ("; a TLS scheduler? give its tls:// address and credentials"
                    if not encrypted and "reset by peer" in detail else "")
            raise InputError("scheduler", f"cannot reach {scheduler!r} within {CONNECT_TIMEOUT:g} s "
                             f"({type(exc).__name__}: {detail}{hint})") from None
        if not encrypted:
            warnings.warn(f"scheduler {scheduler}: neither encrypted nor authenticated: anyone who can connect to "
                          "its port can run code on its workers as their user (use a tls:// scheduler and its "
                          "certificates for a cluster others can reach)", UnsecuredSchedulerWarning, stacklevel=3)
        return c, True
    cluster = local_cluster(n_workers)
    try:
        return Client(cluster, security=cluster.security, set_as_default=False), True
    except BaseException:
        cluster.close()
        raise


def local_cluster(n_workers=None):
    """A local Dask cluster of single-threaded worker processes on 127.0.0.1, in :data:`WORKER_ENV`, reachable
    only with the credential made for it.

    Every connection (client, scheduler, nannies, workers) is mutual TLS with a key and
    self-signed certificate made for this cluster in memory
    (:meth:`distributed.security.Security.temporary`, RSA 2048, SHA-256): a process
    that does not hold them, another user of the machine included, cannot connect,
    let alone run code on the workers. The workers are separate processes that receive
    the credential from their nanny over a pipe.

    Parameters
    ----------
    n_workers : int, optional
        Worker processes (default: one per usable core).

    Returns
    -------
    distributed.LocalCluster
        Without a dashboard or any HTTP page (Dask's plain-HTTP information pages are
        turned off), on ``tls://127.0.0.1``; its ``security`` is the credential
        (connect with ``Client(cluster)``, which takes it). Close it (or use it as a
        context manager) when done.
    """
    from distributed.security import Security

    return local_cluster_with(n_workers, Security.temporary())


def local_cluster_with(n_workers, security):
    """:func:`local_cluster` with the given security; ``None``: Dask's default, plain ``tcp://`` with no
    authentication (for the benchmark's comparison only).

    Parameters
    ----------
    n_workers : int or None
        Worker processes (default: one per usable core).
    security : distributed.security.Security or None

    Returns
    -------
    distributed.LocalCluster
    """
    import dask
    from distributed import LocalCluster

    n = n_workers or len(os.sched_getaffinity(0))
    tls = {} if security is None else {"security": security, "protocol": "tls://"}
    # no HTTP pages: Dask's scheduler and workers serve plain, unauthenticated HTTP beside their TLS port (the
    # scheduler's on 8787 even without a dashboard: workers, logs, task errors, call stacks); with no routes it
    # answers 404 to everything, on a port of the system's choosing (no "Port 8787 is already in use" warning)
    settings = {f"distributed.nanny.pre-spawn-environ.{k}": v for k, v in WORKER_ENV.items()}
    settings.update({"distributed.scheduler.http.routes": [], "distributed.worker.http.routes": []})
    before = dict(os.environ)
    try:
        with dask.config.set(settings):  # the nannies pass this configuration on to their workers
            return LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                host="127.0.0.1", silence_logs=40,
                                scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"}, **tls)
    finally:  # the nannies set these in this process's environment to spawn; they keep their own copy
        for k in set(os.environ) - set(before):
            del os.environ[k]
        for k, v in before.items():
            if os.environ.get(k) != v:
                os.environ[k] = v


def _run_call(call):
    """Run one :class:`~errbudget.experiments.plan.Call` (on a worker): its result and the warnings it raised,
    as (category, message) pairs, to raise again in the client."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = call()
    return out, [(w.category, str(w.message)) for w in caught]


class PlanBatch:
    """The calls of several :class:`~errbudget.experiments.plan.Plan` s, all submitted at once to a cluster.

    The first plans' calls are submitted first (put the longest first). :meth:`result`
    waits for one plan's calls and assembles its record, while the cluster goes on with
    the others; its warnings are raised again here, and a call that raised raises here.

    Parameters
    ----------
    plans : dict
        Key -> Plan.
    client : distributed.Client, optional
    scheduler : str, optional
    n_workers : int, optional
        As :func:`errbudget.sweeps.sweep` (default: a local cluster of one process per core, TLS with
        credentials of its own).
    progress : bool
        One tqdm bar over every call, on stderr.
    desc : str
        The bar's label.
    security : distributed.security.Security, optional
        As :func:`errbudget.sweeps.sweep`: the TLS configuration for ``scheduler``.

    Notes
    -----
    Use it as a context manager (the cluster it made is closed on leaving). Each
    call's numbers depend on its arguments alone, so the records are those of
    :meth:`Plan.run <errbudget.experiments.plan.Plan.run>`, bit for bit, whatever the
    workers.
    """

    def __init__(self, plans, client=None, scheduler=None, n_workers=None, progress=True, desc="plans",
                 security=None):
        from distributed import as_completed
        from tqdm import tqdm

        self.plans = dict(plans)
        self._client, self._owned = connect(client, scheduler, n_workers, security)
        try:
            self.futures = {k: self._client.map(_run_call, p.calls, pure=False) for k, p in self.plans.items()}
        except BaseException:
            self.close()
            raise
        every = [f for fs in self.futures.values() for f in fs]
        self._completed = as_completed(every, loop=self._client.loop)  # not the global default client
        self._bar = tqdm(total=len(every), unit="call", desc=desc, disable=not progress)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def result(self, key):
        """The record of one plan (waiting for its calls).

        Parameters
        ----------
        key
            One of the keys of ``plans``.

        Returns
        -------
        object
            ``plans[key].assemble(results)``.
        """
        import warnings

        futures = self.futures[key]
        while not all(f.done() for f in futures):
            next(self._completed)
            self._bar.update(1)
        results = []
        for f in futures:
            out, caught = f.result()  # a call that raised raises here
            for category, message in caught:
                warnings.warn(message, category, stacklevel=2)
            results.append(out)
        return self.plans[key].assemble(results)

    def close(self):
        """Cancel what is left, close the bar and the cluster made here."""
        if getattr(self, "futures", None):
            self._client.cancel([f for fs in self.futures.values() for f in fs])
        if getattr(self, "_bar", None) is not None:
            self._bar.close()
        if self._owned:
            cluster = getattr(self._client, "cluster", None)
            self._client.close()
            if cluster is not None:
                cluster.close()
            self._owned = False


def run_plans(plans, client=None, scheduler=None, n_workers=None, progress=True, security=None):
    """Run several plans' calls on a cluster at once and assemble each.

    Parameters
    ----------
    plans : dict
        Key -> :class:`~errbudget.experiments.plan.Plan`.
    client, scheduler, n_workers, progress, security
        As :class:`PlanBatch`.

    Returns
    -------
    dict
        Key -> record, the same as each plan's :meth:`~errbudget.experiments.plan.Plan.run`.
    """
    with PlanBatch(plans, client, scheduler, n_workers, progress, security=security) as batch:
        return {k: batch.result(k) for k in batch.plans}
