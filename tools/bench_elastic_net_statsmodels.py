"""statsmodels side of examples/bench_elastic_net.rs (run that first; it writes the data).

    python bench_elastic_net_statsmodels.py DIR SWEEPS [--full]

Fits OLS(y, X).fit_regularized(method='elastic_net', alpha=0.001, L1_wt=0.05, maxiter=SWEEPS)
on DIR/X.f64, DIR/y.f64, times it, and compares with DIR/beta_SWEEPS.f64 (Rust, same sweeps) by
the vectors' README rule (relative error, floor 1e-14 * max|e|). statsmodels' cost per
coordinate update is one full X @ params matvec plus a one-column model, independent of the
sweep, so the 50-sweep time is extrapolated as (time per update) * (updates in 50 sweeps, from
DIR/updates.txt). With --full it also runs the default 50 sweeps and compares with beta_50.f64.
"""
import sys
import time

import numpy as np
import statsmodels.api as sm


def max_rel(a, e):
    floor = 1e-14 * np.max(np.abs(e))
    return float(np.max(np.abs(a - e) / np.maximum(np.abs(e), floor)))


def fit(X, y, sweeps):
    t = time.perf_counter()
    res = sm.OLS(y, X).fit_regularized(method="elastic_net", alpha=0.001, L1_wt=0.05, maxiter=sweeps)
    return res.params, time.perf_counter() - t


def main():
    d, sweeps = sys.argv[1], int(sys.argv[2])
    y = np.fromfile(f"{d}/y.f64", dtype="<f8")
    X = np.fromfile(f"{d}/X.f64", dtype="<f8").reshape(len(y), -1)
    updates_50 = int(open(f"{d}/updates.txt").read().split()[0])
    params, secs = fit(X, y, sweeps)
    rust = np.fromfile(f"{d}/beta_{sweeps}.f64", dtype="<f8")
    # The first sweeps visit every coordinate (no freezing before the second sweep ends).
    updates = X.shape[1] * sweeps if sweeps <= 2 else None
    print(f"statsmodels {sweeps} sweeps on {X.shape}: {secs:.1f} s; max rel diff vs Rust {max_rel(rust, params):.3e}")
    if updates:
        per_update = secs / updates
        print(f"per coordinate update: {per_update * 1e3:.2f} ms; extrapolated 50 sweeps "
              f"({updates_50} updates): {per_update * updates_50:.0f} s")
    if "--full" in sys.argv:
        params50, secs50 = fit(X, y, 50)
        rust50 = np.fromfile(f"{d}/beta_50.f64", dtype="<f8")
        print(f"statsmodels 50 sweeps: {secs50:.1f} s; max rel diff vs Rust {max_rel(rust50, params50):.3e}")
        np.save(f"{d}/statsmodels_beta_50.npy", params50)


if __name__ == "__main__":
    main()
