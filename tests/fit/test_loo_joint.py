"""The hat-matrix leave-one-out of one-stage fits equals refitting without each run."""

import numpy as np
from numpy.testing import assert_allclose

from captive._lsq import EquationProblem, _loo_joint, batched_estimates


def _problem(weights):
    rng = np.random.default_rng(7)
    n = 40
    b = rng.uniform(-0.3, 0.3, n)
    r = np.where(np.arange(n) < 15, 0.0, rng.uniform(0.2, 0.8, n))
    X = np.column_stack([b, r, b * abs(b), b * abs(r)])
    y = X @ [0.4, 0.1, 0.8, 0.4] + 0.01 * rng.standard_normal(n)
    rows = np.ones(n, dtype=bool)
    return EquationProblem("Y", ("Yb", "Yr", "Ybb", "Ybr"), X, y, weights,
                           ((np.arange(4), rows),))


def test_hat_matrix_loo_equals_n_refits_weighted_and_with_a_zero_weight():
    w = np.random.default_rng(3).uniform(0.5, 2.0, 40)
    w[5] = 0.0                                      # a run left out of the fit
    problem = _problem(w)
    counts = 1.0 - np.eye(problem.n)
    refits = batched_estimates(problem, counts)
    slow = problem.y - np.einsum("ij,ij->i", problem.X, refits)
    fast = _loo_joint(problem)
    assert_allclose(fast, slow, rtol=1e-8, atol=1e-12)
    assert np.isfinite(fast).all()
