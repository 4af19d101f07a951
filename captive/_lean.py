"""Memory-lean arithmetic for large campaigns: the same numbers, to the last bit, in less memory.

A campaign of 10^6 runs has columns of 8 MB and designs of 40-50 MB; numpy's whole-array
calls make several copies of them at once (``numpy.linalg.qr`` holds five of its input's size
at its peak). Above :data:`LARGE_RUNS` runs the library takes the routes here, each giving
exactly the bits of the whole-array call it replaces (the tests compare them bit for bit on
campaigns bigger than one chunk); below it, the whole-array calls are the faster ones and stay.

- :func:`qr_projection`: the least-squares QR of ``numpy.linalg.qr`` (LAPACK ``dgeqrf`` then
  ``dorgqr``) done in place on one Fortran-ordered copy of the design, through
  :mod:`scipy.linalg.lapack` (the same LAPACK routines with the same workspace query; numpy's
  own wrapper copies its input twice more and Q twice), then Q made C-ordered as numpy returns
  it, so that ``Q^T b`` is summed by the same BLAS kernel.
- :func:`chunks`: slices of at most :data:`CHUNK` runs, for elementwise maps over the runs
  (each element's value does not depend on the others); a sum over the runs is then made ONE
  reduction over the whole mapped array, never chunk by chunk (numpy's pairwise summation
  rounds differently on pieces).

References
----------
.. [1] E. Anderson et al., "LAPACK Users' Guide", 3rd ed., SIAM, 1999 (``dgeqrf``,
   ``dorgqr``: the Householder QR and the explicit Q).
.. [2] N. J. Higham, "Accuracy and Stability of Numerical Algorithms", 2nd ed., SIAM, 2002,
   section 4.2 (pairwise summation: why a sum is not split into chunks here).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

__all__ = ["CHUNK", "LARGE_RUNS", "chunks", "is_large", "qr_projection"]

#: Runs from which a campaign takes the memory-lean routes (below it, whole-array calls).
LARGE_RUNS = 1 << 16
#: Runs per slice of an elementwise map over the runs.
CHUNK = 1 << 16


def is_large(n_runs: int) -> bool:
    """Whether a campaign of ``n_runs`` runs takes the memory-lean routes."""
    return n_runs >= LARGE_RUNS


def chunks(n: int, size: int = CHUNK) -> Iterator[slice]:
    """Consecutive slices of at most ``size`` of ``range(n)``."""
    for start in range(0, n, size):
        yield slice(start, min(start + size, n))


def qr_projection(X: np.ndarray, sw: np.ndarray | None, b: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """``(q.T @ b, r)`` of ``q, r = numpy.linalg.qr(X * sw[:, None])`` (of ``X`` itself when
    ``sw`` is None: unit weights), bit for bit.

    The weighted design is made once, Fortran-ordered (the layout LAPACK works in, which
    numpy's wrapper copies to and back); ``dgeqrf`` and ``dorgqr`` overwrite it in place, and Q
    is copied to C order, numpy's, before the product (its BLAS kernel depends on the layout).
    Peak: two copies of the design, where ``numpy.linalg.qr`` holds five.

    Parameters
    ----------
    X : ndarray, shape (n, p), n >= p
        The design (unweighted).
    sw : ndarray, shape (n,), or None
        Square roots of the weights; None for unit weights.
    b : ndarray, shape (n,)
        The weighted response ``y * sw``.

    Raises
    ------
    numpy.linalg.LinAlgError
        When LAPACK reports an illegal argument (as numpy's ``qr`` would).
    """
    from scipy.linalg import lapack

    n, p = X.shape
    work = np.empty((n, p), order="F")
    if sw is None:
        work[...] = X                            # X itself, in LAPACK's layout
    else:
        np.multiply(X, sw[:, None], out=work)    # X * sw[:, None], in LAPACK's layout
    del X                                        # (a design made for this call goes here)
    geqrf, orgqr = lapack.get_lapack_funcs(("geqrf", "orgqr"), (work,))
    # the optimal workspace, asked first as numpy does (the block size follows from it)
    lwork = max(1, p, int(geqrf(work, lwork=-1)[2][0].real))
    qr, tau, _, info = geqrf(work, lwork=lwork, overwrite_a=True)   # (qr is work, in place)
    if info != 0:
        raise np.linalg.LinAlgError(f"dgeqrf: info {info}")
    r = np.triu(qr[:p, :])
    lwork = max(1, p, int(orgqr(qr, tau, lwork=-1)[1][0].real))
    q, _, info = orgqr(qr, tau, lwork=lwork, overwrite_a=True)
    if info != 0:
        raise np.linalg.LinAlgError(f"dorgqr: info {info}")
    del qr, work
    q_c = np.ascontiguousarray(q)               # numpy's q is C-ordered
    del q
    return q_c.T @ b, r
