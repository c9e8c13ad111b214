"""Overlapping Allan deviation of a run given chunk by chunk, in bounded memory (:class:`StreamingAllan`).

The short averaging factors are summed on the fly from a small ring buffer, the long
ones at the end from the stored phase, kept in memory up to a limit and in a
temporary file beyond it. The figures are those of :func:`~errbudget.analysis.allan.deviation.oadev`
on the whole series, to rounding.
"""
from __future__ import annotations

import os
import shutil
import tempfile

import numpy as np
from numba import njit, prange

from ...errors import InputError, InputTypeError
from ..._validate import as_int, as_positive, check_memory, format_bytes, memory_limit
from .core import MAX_PHASE, REF_SAMPLES, as_series, column_scale, d2_sums, sq2
from .deviation import augment_pairs, record_from_sums, run_factors, split_covariance, want_covariance

__all__ = ["StreamingAllan", "check_phase_room"]


@njit(cache=True, nogil=True)
def _ring_update(ring, j0, npts, ms, S):
    """Add the second differences ending at phase points j0 .. j0 + npts - 1.

    ``ring`` (C, L) holds phase point j at column j % L; each factor is summed over
    runs of j in which none of the three columns wraps (plain slices for :func:`_sq2`).
    """
    C, L = ring.shape
    end = j0 + npts
    for k in range(ms.shape[0]):
        m = ms[k]
        j = max(j0, 2 * m)
        while j < end:
            i2 = j % L
            i1 = (j - m) % L
            i0 = (j - 2 * m) % L
            seg = min(end - j, L - i2, L - i1, L - i0)
            for c in range(C):
                r = ring[c]
                S[k, c] += sq2(r[i0: i0 + seg], r[i1: i1 + seg], r[i2: i2 + seg])
            j += seg


@njit(cache=True, nogil=True)
def _stream_phase(y, ref, scale, last, ring, j0, out):
    """Phase of a piece, x_j = x_{j-1} + (y scale - ref) (the order of numpy's cumsum; ``scale`` a power
    of two per column, ``ref`` in scaled units), into the ring (C, L) at columns j % L and, for its first
    S <= C columns, into out (S, npts); last (C,) carries x across pieces."""
    C, L = ring.shape
    for c in range(C):
        x = last[c]
        rc = ring[c]
        s = scale[c]
        col = j0 % L
        if c < out.shape[0]:
            oc = out[c]
            for i in range(y.shape[0]):
                x += y[i, c] * s - ref[c]
                rc[col] = x
                oc[i] = x
                col += 1
                if col == L:
                    col = 0
        else:
            for i in range(y.shape[0]):
                x += y[i, c] * s - ref[c]
                rc[col] = x
                col += 1
                if col == L:
                    col = 0
        last[c] = x


#: as :func:`~errbudget.analysis.allan.core.sq2`'s: LLVM vectorises the sums (their order changes at rounding level)
_FASTMATH = {"reassoc", "contract"}


@njit(cache=True, nogil=True, fastmath=_FASTMATH)
def _sq2_pair(a0, a1, a2, b0, b1, b2, wa, wb):
    """sum_q (wa d_a[q] + wb d_b[q])^2, ``d = x_j - 2 x_{j-m} + x_{j-2m}`` of two phase rows (a0, a1, a2 and
    b0, b1, b2 at j - 2m, j - m, j): a pair mean's second differences on its own scale from its
    components' on theirs (``wa``, ``wb`` powers of two)."""
    acc = 0.0
    for q in range(a0.shape[0]):
        d = wa * (a2[q] - 2.0 * a1[q] + a0[q]) + wb * (b2[q] - 2.0 * b1[q] + b0[q])
        acc += d * d
    return acc


@njit(cache=True, parallel=True)
def _pair_sums(xT, ms, pa, pb, wa, wb, out):
    """out[k, p] = :func:`_sq2_pair` of rows pa[p], pb[p] of the phase xT (S, n) at factor ms[k]."""
    n = xT.shape[1]
    for k in prange(ms.shape[0]):
        m = ms[k]
        for p in range(pa.shape[0]):
            ra, rb = xT[pa[p]], xT[pb[p]]
            out[k, p] = _sq2_pair(ra[: n - 2 * m], ra[m: n - m], ra[2 * m:], rb[: n - 2 * m], rb[m: n - m],
                                  rb[2 * m:], wa[p], wb[p])


def check_phase_room(n, C, ms, ram_bytes, spill_dir, phase_buffer, name):
    """Where :class:`StreamingAllan` keeps the phase of a run: in memory, or the directory of a temporary file.

    Parameters
    ----------
    n : int
        Rate samples of the run.
    C : int
        Columns of phase stored (the components: the pair means of the covariance are
        derived from them).
    ms : array_like of int
        The averaging factors.
    ram_bytes : float
        Memory allowed for the phase, bytes.
    spill_dir : str or os.PathLike or None
        The directory of the file (None: the system's temporary directory).
    phase_buffer : ndarray or None
        Memory given for the phase.
    name : str
        The parameter named when the disk has not the room.

    Returns
    -------
    str or None
        None: in memory (a buffer given, no long factor, or within ``ram_bytes`` and
        the memory budget); else the directory of the temporary file.

    Raises
    ------
    ValueError
        ``name``: the phase does not fit on the disk.
    """
    if phase_buffer is not None or not np.any(2 * np.asarray(ms) > StreamingAllan._SHORT):
        return None
    nbytes = 8.0 * (n + 1) * C
    if nbytes <= min(ram_bytes, memory_limit()):
        return None
    where = tempfile.gettempdir() if spill_dir is None else os.fspath(spill_dir)
    free = shutil.disk_usage(where).free
    if nbytes > free:
        raise InputError(name, f"the phase of {n} samples x {C} components needs {format_bytes(nbytes)} on disk "
                         f"in {where} ({format_bytes(free)} free){'; spill_dir sets the directory' if name == 'n' else ''}")
    return where


class StreamingAllan:
    """Overlapping Allan deviation of a run given chunk by chunk, in bounded memory.

    Parameters
    ----------
    tau0 : float
        Sample interval, s.
    n : int
        Total number of rate samples the run will have (fixes the averaging factors).
    taus : {'octave', 'decade'} or array_like
        See :func:`averaging_factors`.
    n_components : int
        Columns of each chunk (3 for omega).
    ram_bytes : float
        Memory for the stored phase (default 512 MB): up to this size (and the memory
        budget, :func:`errbudget._validate.memory_limit`) the phase of the whole run is
        kept in memory, beyond it in a temporary file (refused up front, naming ``n``,
        when the disk has not the room).
    spill_dir : str or os.PathLike, optional
        An existing directory for that file (default: the system's temporary directory).
    phase_buffer : ndarray, shape (C', >= n + 1), optional
        Memory to keep the phase in, instead of allocating it (for several runs in a
        row: fresh memory is faulted in page by page on first touch); ``C' = C``, the
        components (a buffer of ``C (C + 1) / 2`` rows, room for the pair means, is
        taken too: its first C rows are used).
    covariance : bool or None
        Also the components' Allan covariance (:attr:`AllanDeviation.cov`): the pair
        means ``(y_a + y_b) / 2`` are accumulated as further columns (in the ring; for
        the long factors their second differences are those of the components' stored
        phase, so that the stored phase has C rows whatever the pairs). None (default):
        for 2 to :data:`COVARIANCE_MAX_COMPONENTS` components.

    Notes
    -----
    Short factors (``2 m <= 2^15``) are summed as the chunks arrive, from a ring
    buffer of the last ``2^16 + 2^16`` phase points that stays in cache; longer ones
    need points far back and are summed by :meth:`result` from the stored phase, with
    the compiled, parallel kernel of :func:`oadev` (in memory) or in blocks of 2^18
    rows read from the file. The phase reference is the mean of the first 4096
    samples, as in :func:`oadev`, so the two agree to rounding (1e-14 relative); the
    power-of-two scale of each column comes from the samples held back for it (at
    least the first 4096), so a run whose later samples grow by more than ~1e150
    times overflows and is refused by :meth:`result` (``y``).
    Memory: the ring (3 MB for C = 3), the stored phase up to ``ram_bytes``, and 3
    blocks (18 MB) while the file is read.

    Examples
    --------
    >>> from errbudget.analysis.allan import oadev
    >>> y = np.random.default_rng(1).standard_normal((10000, 3))
    >>> acc = StreamingAllan(1.0, len(y), n_components=3)
    >>> for part in np.array_split(y, 7):
    ...     acc.update(part)
    >>> np.allclose(acc.result().dev, oadev(y, 1.0).dev, rtol=1e-12)
    True
    """

    _BLOCK = 1 << 18
    _PIECE = 1 << 16
    _SHORT = 1 << 15  # factors with 2 m <= _SHORT are summed from the ring
    RAM_BYTES = 512e6  #: the default of ``ram_bytes``

    def __init__(self, tau0, n, taus="octave", n_components=3, ram_bytes=RAM_BYTES, spill_dir=None,
                 phase_buffer=None, covariance=None):
        self.tau0 = as_positive(tau0, "tau0", "s")
        self.n = as_int(n, "n", minimum=1, maximum=MAX_PHASE - 1)
        self.n_out = as_int(n_components, "n_components", minimum=1, maximum=1 << 40)
        self.covariance = want_covariance(covariance, self.n_out)
        if self.covariance and self.n_out > 1000:
            raise InputError("covariance", f"the covariance of {self.n_out} components takes "
                             f"{self.n_out * (self.n_out + 1) // 2} columns; give covariance=False")
        self.C = self.n_out * (self.n_out + 1) // 2 if self.covariance else self.n_out
        self.ms = run_factors(self.n, self.tau0, taus, "n")
        ram_bytes = as_positive(ram_bytes, "ram_bytes", "bytes")
        if spill_dir is not None:
            if not isinstance(spill_dir, (str, os.PathLike)):
                raise InputTypeError("spill_dir", f"expected a directory path, got {type(spill_dir).__name__} "
                                f"{spill_dir!r:.60}")
            if not os.path.isdir(spill_dir):
                raise InputError("spill_dir", f"{os.fspath(spill_dir)!r} is not a directory")
        buf = phase_buffer
        if buf is not None:
            if not isinstance(buf, np.ndarray):
                raise InputTypeError("phase_buffer", f"expected a float64 ndarray, got {type(buf).__name__}")
            if buf.dtype != np.float64 or buf.ndim != 2 or buf.shape[0] not in (self.n_out, self.C) \
                    or buf.shape[1] < self.n + 1 or not buf.flags.writeable:
                raise InputError("phase_buffer", f"expected a writeable float64 array of shape ({self.n_out}, >= "
                                 f"{self.n + 1}), got {buf.dtype} {buf.shape}")
        short = 2 * self.ms <= self._SHORT
        self._ms_ring, self._ms_long = self.ms[short], self.ms[~short]
        self._L = int(min(self._SHORT + self._PIECE, self.n + 1))
        check_memory(8.0 * self.C * (self._L + len(self.ms) + 2), "n_components",
                     f"the ring buffer of {self.C} components")
        self._ring = np.zeros((self.C, self._L))
        self._S_ring = np.zeros((len(self._ms_ring), self.C))
        self._j = 1  # next phase index to write (x_0 = 0 is in the ring)
        self._last = np.zeros(self.C)  # phase of the last point written
        self._ref = None
        self._scale = self._exp = None  # power of two per column (from the first samples; see oadev)
        self._first = []
        self._phase = self._file = None
        S = self.n_out  # phase rows stored: the components (the pairs' long sums are derived from them)
        self._pa = np.array([a for a in range(S) for b in range(a + 1, S)] if self.covariance else [], np.int64)
        self._pb = np.array([b for a in range(S) for b in range(a + 1, S)] if self.covariance else [], np.int64)
        if self._ms_long.size:
            where = check_phase_room(self.n, S, self.ms, ram_bytes, spill_dir, buf, "n")
            if buf is not None:
                self._phase = buf[:S, : self.n + 1]
                self._phase[:, 0] = 0.0
            elif where is None:
                self._phase = np.zeros((S, self.n + 1))
            else:
                fd, self._path = tempfile.mkstemp(prefix="errbudget-allan-", suffix=".f64", dir=spill_dir)
                self._file = os.fdopen(fd, "w+b")
                self._file.write(np.zeros(S).tobytes())

    @property
    def count(self):
        """Rate samples received so far."""
        return self._j - 1

    def update(self, y):
        """Add the next chunk of rate samples.

        Parameters
        ----------
        y : array_like, shape (c, C) or (c,)
            Rate samples in time order (one column per component), e.g. rad/s.
        """
        y = as_series(y)
        if y.shape[1] != self.n_out:
            raise InputError("y", f"expected {self.n_out} columns, got shape {y.shape}")
        if self.covariance:
            y = augment_pairs(y)
        if self.count + sum(len(a) for a in self._first) + len(y) > self.n:
            raise InputError("y", f"more samples than the n = {self.n} announced")
        if not len(y):
            return
        if self._ref is None:
            # the reference needs the first samples; hold chunks back until there are enough
            self._first.append(y.copy())
            if sum(len(a) for a in self._first) < min(REF_SAMPLES, self.n):
                return
            y = self._start()
        for a in range(0, len(y), self._PIECE):
            self._add(y[a:a + self._PIECE])

    def _start(self):
        """The scale and the reference from the chunks held back; returns them stacked."""
        y = np.vstack(self._first)
        self._first = []
        self._scale, self._exp = column_scale(y)
        self._ref = (y[:REF_SAMPLES] * self._scale).mean(axis=0)
        return y

    def _add(self, y):
        j0, npts = self._j, len(y)
        if self._phase is not None:
            out = self._phase[:, j0:j0 + npts]  # written in place
        else:  # the file's rows, or none (no long factor)
            out = np.empty((self.n_out if self._file is not None else 0, npts))
        _stream_phase(y, self._ref, self._scale, self._last, self._ring, j0, out)
        _ring_update(self._ring, j0, npts, self._ms_ring, self._S_ring)
        if self._file is not None:
            self._file.write(np.ascontiguousarray(out.T).tobytes())
        self._j += npts

    def result(self):
        """The Allan deviation of everything received; all n samples must have arrived.

        Returns
        -------
        AllanDeviation
        """
        if self._first:  # fewer samples than the reference window: flush them
            self._add(self._start())
        if self.count != self.n:
            raise InputError("n", f"announced {self.n} samples, received {self.count}")
        S = np.zeros((len(self.ms), self.C))
        S[: len(self._ms_ring)] = self._S_ring  # ms is sorted: the short factors come first
        long_rows = slice(len(self._ms_ring), len(self.ms))
        wa, wb = self._pair_weights()
        if self._phase is not None:
            part = np.zeros((len(self._ms_long), self.C))
            d2_sums(self._phase, self._ms_long, part)  # the components' columns
            if self.covariance:
                pairs = np.zeros((len(self._ms_long), self.C - self.n_out))
                _pair_sums(self._phase, self._ms_long, self._pa, self._pb, wa, wb, pairs)
                part[:, self.n_out:] = pairs
            S[long_rows] = part
        elif self._file is not None:
            self._file.flush()
            npts, rows = self.n + 1, self.n_out
            for k, m in enumerate(self._ms_long, start=len(self._ms_ring)):
                for a in range(2 * m, npts, self._BLOCK):
                    b = min(a + self._BLOCK, npts)
                    blk = [np.fromfile(self._path, dtype=np.float64, count=(b - a) * rows,
                                       offset=(a - s) * 8 * rows).reshape(b - a, rows).T.copy()
                           for s in (2 * m, m, 0)]
                    for c in range(rows):
                        S[k, c] += sq2(blk[0][c], blk[1][c], blk[2][c])
                    for p, (ia, ib) in enumerate(zip(self._pa, self._pb), start=rows):
                        S[k, p] += _sq2_pair(blk[0][ia], blk[1][ia], blk[2][ia], blk[0][ib], blk[1][ib], blk[2][ib],
                                             wa[p - rows], wb[p - rows])
        out = record_from_sums(S, self.ms, self.n, self.tau0, self._exp)
        return split_covariance(out, self.n_out) if self.covariance else out

    def _pair_weights(self):
        """``wa, wb`` (P,): a pair mean's second difference on its own scale from its components' on theirs,
        ``0.5 scale_p / scale_a`` and ``0.5 scale_p / scale_b`` (powers of two)."""
        if not self.covariance or self._scale is None:
            return np.zeros(0), np.zeros(0)
        p = np.arange(self.n_out, self.C)
        return 0.5 * self._scale[p] / self._scale[self._pa], 0.5 * self._scale[p] / self._scale[self._pb]

    def close(self):
        """Release the stored phase and remove the temporary file, if any."""
        self._phase = None
        if self._file is not None:
            self._file.close()
            os.unlink(self._path)
            self._file = None

    def __del__(self):
        try:
            self.close()
        except Exception:  # pragma: no cover - interpreter shutdown
            pass
