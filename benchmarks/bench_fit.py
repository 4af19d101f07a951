"""Benchmark: ``captive.fit`` of a 100-run campaign against floors measured in the same run.

    python benchmarks/bench_fit.py [--runs 100] [--repeat 500]

On one synthetic campaign (``benchmarks/archive.py``, ship H, ``inoue1981``), best of
``--repeat`` calls each, one BLAS thread:

- ``captive.fit(campaign)``: the default fit (OLS, identifiability check, leave-one-out
  residuals, variance inflation, condition numbers, the inertia-declaration check); its tables
  (DataFrames) and statsmodels results are made on first access, and the second line times the
  fit with its coefficient and diagnostics tables read;
- a lean numpy fit of the same two regressions giving the same estimates, standard errors and
  95 % intervals (design, ``lstsq``, ``(X'X)^-1``, Student's t from scipy.special);
- statsmodels OLS on an ndarray design (``OLS(y, X).fit()`` and its params, bse, conf_int);
- statsmodels' formula interface (``smf.ols("Y ~ 0 + ...", data)``), the way the nearest
  open-source peer fits, for reference.

Target (issue 17): ``captive.fit`` <= 1 ms for 100 runs.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from archive import D_M, RHO, L, make_archive  # noqa: E402
from timing import best  # noqa: E402


def designs(runs: pd.DataFrame) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    b = np.radians(runs["beta_deg"].to_numpy())
    r = runs["r_prime"].to_numpy()
    q = 0.5 * RHO * L * D_M * runs["U"].to_numpy() ** 2
    return {"Y": (np.column_stack([b, r, b * np.abs(b), b * np.abs(r), r * np.abs(r)]),
                  runs["Y"].to_numpy() / q),
            "N": (np.column_stack([b, -r, r * np.abs(r), b * r * r, b * b * r]),
                  runs["N"].to_numpy() / (q * L))}


def lean_fit(problems: dict[str, tuple[np.ndarray, np.ndarray]]) -> dict[str, np.ndarray]:
    from scipy.special import stdtrit

    out = {}
    for eq, (X, y) in problems.items():
        params, *_ = np.linalg.lstsq(X, y, rcond=None)
        resid = y - X @ params
        n, p = X.shape
        s2 = resid @ resid / (n - p)
        se = np.sqrt(np.diag(s2 * np.linalg.inv(X.T @ X)))
        q = stdtrit(n - p, 0.975)
        out[eq] = np.column_stack([params, se, params - q * se, params + q * se])
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--repeat", type=int, default=500)
    args = parser.parse_args()
    import statsmodels.api as sm
    import statsmodels.formula.api as smf

    from captive import fit, load_campaign

    with tempfile.TemporaryDirectory() as tmp:
        folder = make_archive(Path(tmp), 1, args.runs)[0]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            campaign = load_campaign(folder)
        raw = pd.read_csv(folder / "runs.csv")
    problems = designs(raw)
    ours = best(lambda: fit(campaign), args.repeat)

    def fit_and_tables() -> None:
        result = fit(campaign)
        result.coefficients, result.diagnostics                 # noqa: B018 - made here

    with_tables = best(fit_and_tables, args.repeat)
    lean = best(lambda: lean_fit(problems), args.repeat)

    def statsmodels_ols() -> None:
        for X, y in problems.values():
            res = sm.OLS(y, X).fit()
            res.params, res.bse, res.conf_int()                 # noqa: B018

    ols = best(statsmodels_ols, max(args.repeat // 5, 20))
    frame = pd.DataFrame({"b": np.radians(raw["beta_deg"]), "r": raw["r_prime"]})
    frame["Yp"], frame["Np"] = problems["Y"][1], problems["N"][1]

    def formula() -> None:
        for text in ("Yp ~ 0 + b + r + I(b*abs(b)) + I(b*abs(r)) + I(r*abs(r))",
                     "Np ~ 0 + b + I(-r) + I(r*abs(r)) + I(b*r*r) + I(b*b*r)"):
            res = smf.ols(text, data=frame).fit()
            res.params, res.bse, res.conf_int()                 # noqa: B018

    peer = best(formula, max(args.repeat // 50, 5))
    same = lean_fit(problems)["Y"][:, 0]
    mine = fit(campaign).coefficients.loc[["Yb", "Yr", "Ybb", "Ybr", "Yrr"], "value"].to_numpy()
    agree = float(np.max(np.abs(same - mine) / np.abs(same)))
    print(f"fit of a {args.runs}-run campaign (inoue1981, Y and N), one BLAS thread, best of "
          f"{args.repeat}:")
    print(f"  captive.fit                                {1e3 * ours:8.3f} ms "
          f"(target <= 1 ms: {'met' if ours <= 1e-3 else 'NOT met'})")
    print(f"  captive.fit, coefficient and diagnostic tables read "
          f"{1e3 * with_tables:8.3f} ms")
    print(f"  lean numpy fit, same estimates and intervals {1e3 * lean:8.3f} ms "
          f"(captive.fit / lean = {ours / lean:.1f}; estimates agree to {agree:.1e})")
    print(f"  statsmodels OLS on ndarrays                 {1e3 * ols:8.3f} ms "
          f"(captive.fit / OLS = {ours / ols:.2f})")
    print(f"  statsmodels formula interface (reference)   {1e3 * peer:8.3f} ms "
          f"(captive.fit is {peer / ours:.1f}x faster)")


if __name__ == "__main__":
    main()
