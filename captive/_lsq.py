"""Batched weighted least squares: many resampled fits of one regression problem at once.

The fitters in :mod:`captive.fit` solve each equation once with statsmodels. Resampling (the
bootstrap over runs, leave-one-run-out residuals) refits the same design with the runs counted
0, 1, 2, ... times; with a count matrix ``C`` (resamples x runs) every refit's normal equations
are one matrix product, ``C @ (x_i x_i^T)``, and the solves are one batched call. A staged
problem (pure-drift terms from the OTT runs, frozen, then the r' terms from the RAT runs) is two
such solves, the second with the first stage's estimates subtracted resample by resample.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._lazy import defer_fields

__all__ = ["EquationProblem", "batched_estimates", "loo_residuals"]

# Largest condition number of a normal matrix (columns scaled to unit diagonal) that is solved:
# cond(X^T X) = cond(X)^2, so this accepts designs up to cond(X) = 1e6. Resamples beyond it (a
# resample that lost every run at some drift angle) count as failed.
MAX_NORMAL_CONDITION = 1e12


@dataclass(frozen=True)
class EquationProblem:
    """One equation's regression as solved, kept for resampling.

    Attributes
    ----------
    equation : {"X", "Y", "N"}
    names : tuple of str
        The estimated terms, in column order.
    X : ndarray, shape (n_runs, p)
        Regressors of the estimated terms at every run (zero-weight rows allowed).
    y : ndarray, shape (n_runs,)
        Response with the contribution of any fixed coefficients taken out.
    weights : ndarray, shape (n_runs,)
        Weight of each run in the fit (standard-error weights, robust weights; 1 for OLS).
    stages : tuple of (column indices, row mask)
        One stage for a joint fit; two for a staged fit, solved in order, each with the earlier
        stages' estimates frozen.
    base_weights : ndarray or None
        The weights the fit started from (the relative standard-error weights of WLS, 1 for
        OLS and RLM), from which the fit can be made again; None: as ``weights``.
    weight_scale : float
        The mean of the absolute weights (1/se'^2 of WLS) that ``base_weights`` are relative to.
    """

    equation: str
    names: tuple[str, ...]
    X: np.ndarray
    y: np.ndarray
    weights: np.ndarray
    stages: tuple[tuple[np.ndarray, np.ndarray], ...]
    base_weights: np.ndarray | None = None
    weight_scale: float = 1.0

    @property
    def n(self) -> int:
        return int(self.y.shape[0])       # (the design may be made when read: not for this)

    @property
    def p(self) -> int:
        return len(self.names)


# a huge campaign's design is made again from its runs when first read (captive.fit)
defer_fields(EquationProblem, ("X",))


def _outer_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise outer products flattened: shape (n, p_a * p_b)."""
    return (a[:, :, None] * b[:, None, :]).reshape(a.shape[0], -1)


def _solvable(A: np.ndarray) -> np.ndarray:
    """Which of a stack of normal matrices are well enough conditioned to solve."""
    d = np.einsum("bii->bi", A)
    ok = np.all(d > 0, axis=1)
    out = np.zeros(A.shape[0], dtype=bool)
    if ok.any():
        s = 1.0 / np.sqrt(d[ok])
        scaled = A[ok] * s[:, :, None] * s[:, None, :]
        out[ok] = np.linalg.cond(scaled) < MAX_NORMAL_CONDITION
    return out


def batched_estimates(problem: EquationProblem, counts: np.ndarray) -> np.ndarray:
    """Weighted least-squares estimates for each row of a run-count matrix.

    Parameters
    ----------
    problem : EquationProblem
    counts : ndarray, shape (n_resamples, n_runs)
        How many times each run enters each refit (0 leaves it out).

    Returns
    -------
    ndarray, shape (n_resamples, p)
        Estimates in ``problem.names`` order; a row of NaN where a refit's design was singular.
    """
    counts = np.asarray(counts, dtype=float)
    B = counts.shape[0]
    theta = np.full((B, problem.p), np.nan)
    if problem.p == 0:
        return theta
    ok = np.ones(B, dtype=bool)
    cw = counts * problem.weights
    done: list[int] = []
    for cols, rows in problem.stages:
        cols = np.asarray(cols, dtype=int)
        if cols.size == 0:
            continue
        Xs = problem.X[np.ix_(rows, cols)]
        c = cw[:, rows]
        q = cols.size
        A = (c @ _outer_rows(Xs, Xs)).reshape(B, q, q)
        rhs = c @ (Xs * problem.y[rows, None])
        if done:
            Xd = problem.X[np.ix_(rows, np.asarray(done))]
            M = (c @ _outer_rows(Xs, Xd)).reshape(B, q, len(done))
            rhs = rhs - np.einsum("bij,bj->bi", M, np.nan_to_num(theta[:, done]))
        good = _solvable(A)
        sol = np.full((B, q), np.nan)
        if good.any():
            sol[good] = np.linalg.solve(A[good], rhs[good][..., None])[..., 0]
        theta[:, cols] = sol
        ok &= good
        done.extend(cols.tolist())
    theta[~ok] = np.nan
    return theta


def loo_residuals(problem: EquationProblem) -> np.ndarray:
    """Leave-one-run-out residuals: each run's response less the prediction of the fit without it.

    Runs of zero weight are not in the fit, so their leave-one-out residual is their ordinary
    residual. NaN where leaving the run out makes the design singular.
    """
    n = problem.n
    if problem.p == 0:
        return problem.y.copy()
    if len(problem.stages) == 1 and np.asarray(problem.stages[0][0]).size == problem.p:
        return _loo_joint(problem)
    counts = 1.0 - np.eye(n)
    theta = batched_estimates(problem, counts)
    return problem.y - np.einsum("ij,ij->i", problem.X, theta)


def _loo_joint(problem: EquationProblem) -> np.ndarray:
    """Leave-one-out residuals of a one-stage fit from the hat matrix: e_i / (1 - h_ii).

    Exact for (weighted) least squares, and O(n p^2) instead of n refits.
    """
    cols, rows = problem.stages[0]
    cols = np.asarray(cols, dtype=int)
    in_stage = np.zeros(problem.n, dtype=bool)
    in_stage[rows] = True
    w = np.where(in_stage, problem.weights, 0.0)
    active = w > 0
    # (the selections below also fix the arrays' memory layout, which BLAS sums depend on in
    # the last bit: keep them as they are for the numbers to stay the same)
    design = problem.X
    X = design[:, cols]
    sw = np.sqrt(w[active])
    if (design.flags.c_contiguous and np.array_equal(cols, np.arange(design.shape[1]))
            and bool(active.all()) and bool(np.all(sw == 1.0))):
        A = design            # (X[active] * 1: the design's own values, C-ordered as it is)
    else:
        A = X[active]
        A *= sw[:, None]                    # (in place: the same numbers, one copy fewer)
    G = A.T @ A
    out = np.full(problem.n, np.nan)
    if not _solvable_one(G):
        return out
    G_inv = np.linalg.inv(G)
    theta = G_inv @ (A.T @ (sw * problem.y[active]))
    resid = problem.y - X @ theta
    h = np.einsum("ij,jk,ik->i", A, G_inv, A)
    with np.errstate(divide="ignore", invalid="ignore"):
        loo = resid[active] / (1.0 - h)
    loo[h > 1.0 - 1e-10] = np.nan           # leaving this run out makes the design singular
    out[active] = loo
    out[~active] = resid[~active]           # not in the fit: its ordinary residual
    return out


def _solvable_one(A: np.ndarray) -> bool:
    """:func:`_solvable` of one normal matrix (the same arithmetic)."""
    d = np.diag(A)
    if not np.all(d > 0):
        return False
    s = 1.0 / np.sqrt(d)
    singular = np.linalg.svd(A * s[:, None] * s[None, :], compute_uv=False)
    with np.errstate(divide="ignore", invalid="ignore"):
        return bool(singular[0] / singular[-1] < MAX_NORMAL_CONDITION)
