"""The reference value of every statistics case kind (schema: tests/vectors/stats/README.md),
computed by scipy / statsmodels / numpy. `evaluate(kind, params, inputs)` returns the `expected`
object of a case; `meta(kind, params, inputs)` the informational fields that go with it.

The two legacy conventions are not in current scipy; they are the documented formulas of
scipy < 1.7 (`mannwhitneyu` without `alternative`) and scipy < 1.3 (`ks_2samp`), written out here
with current scipy's special functions (docs/statistics.md).
"""
import numpy as np
import scipy
import scipy.signal
import scipy.special
import scipy.stats
import statsmodels
import statsmodels.api as sm


def versions():
    return f"scipy {scipy.__version__} / statsmodels {statsmodels.__version__} / numpy {np.__version__}"


def _test(r):
    return {"statistic": float(r.statistic), "pvalue": float(r.pvalue)}


def mannwhitneyu_legacy(x, y):
    """scipy < 1.7, `mannwhitneyu(x, y)` (alternative=None, use_continuity=True): U = min(U1, U2),
    one-sided normal approximation with tie correction and continuity 0.5."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    n1, n2 = len(x), len(y)
    ranked = scipy.stats.rankdata(np.concatenate((x, y)))
    u1 = n1 * n2 + (n1 * (n1 + 1)) / 2.0 - np.sum(ranked[:n1], axis=0)
    u2 = n1 * n2 - u1
    t = scipy.stats.tiecorrect(ranked)
    sd = np.sqrt(t * n1 * n2 * (n1 + n2 + 1) / 12.0)
    z = (max(u1, u2) - (n1 * n2 / 2.0 + 0.5)) / sd
    return {"statistic": float(min(u1, u2)), "pvalue": float(scipy.special.ndtr(-abs(z)))}


def ks_2samp_legacy(x, y):
    """scipy < 1.3 `ks_2samp`: raw D, p = Q_KS((sqrt(en) + 0.12 + 0.11/sqrt(en)) D)."""
    d1, d2 = np.sort(np.asarray(x, float)), np.sort(np.asarray(y, float))
    n1, n2 = len(d1), len(d2)
    both = np.concatenate([d1, d2])
    cdf1 = np.searchsorted(d1, both, side="right") / (1.0 * n1)
    cdf2 = np.searchsorted(d2, both, side="right") / (1.0 * n2)
    d = np.max(np.absolute(cdf1 - cdf2))
    en = np.sqrt(n1 * n2 / float(n1 + n2))
    return {"statistic": float(d), "pvalue": float(scipy.special.kolmogorov((en + 0.12 + 0.11 / en) * d))}


def fano(counts, ddof):
    """Per row var(ddof)/mean, zero-mean rows skipped (None), and the mean over the others."""
    per_row = []
    for row in counts:
        row = np.asarray(row, float)
        m = np.mean(row)
        per_row.append(None if m == 0 else float(np.var(row, ddof=ddof) / m))
    kept = [v for v in per_row if v is not None]
    return {"ff_per_row": per_row, "ff_mean": float(np.mean(kept))}


def elastic_net(X, y, params):
    fit = sm.OLS(np.asarray(y, float), np.asarray(X, float)).fit_regularized(
        method="elastic_net",
        alpha=params["alpha"],
        L1_wt=params["L1_wt"],
        maxiter=params.get("maxiter", 50),
        cnvrg_tol=params.get("cnvrg_tol", 1e-10),
        zero_tol=params.get("zero_tol", 1e-8),
        refit=params.get("refit", False),
    )
    return fit


def pca_pc1(X):
    """PC1 of the column-centred data (ddof-1 covariance), sign: largest-|loading| entry positive."""
    X = np.asarray(X, float)
    xc = X - X.mean(axis=0)
    _, s, vt = np.linalg.svd(xc, full_matrices=False)
    v = vt[0]
    if v[np.argmax(np.abs(v))] < 0:
        v = -v
    var = s**2 / (X.shape[0] - 1)
    return {
        "scores": (xc @ v).tolist(),
        "loading": v.tolist(),
        "explained_variance": float(var[0]),
        "explained_variance_ratio": float(var[0] / var.sum()),
    }


def error_metrics(target, pred):
    t, p = np.asarray(target, float), np.asarray(pred, float)
    e = p - t
    mse = float(np.mean(e**2))
    rmse = float(np.sqrt(mse))
    return {
        "mse": mse,
        "rmse": rmse,
        "nrmse_range": rmse / float(np.max(t) - np.min(t)),
        "nrmse_std": rmse / float(np.std(t)),
        "nrmse_mean": rmse / float(np.mean(t)),
        "nmse_var": mse / float(np.var(t)),
        "nmse_sumsq": float(np.sum(e**2) / np.sum(t**2)),
    }


def evaluate(kind, params, inputs):
    """The `expected` object of one case."""
    p, i = params or {}, inputs
    if kind == "levene":
        return _test(scipy.stats.levene(*[np.asarray(s, float) for s in i["samples"]], center=p.get("center", "median")))
    if kind == "mannwhitneyu":
        return _test(
            scipy.stats.mannwhitneyu(
                np.asarray(i["x"], float), np.asarray(i["y"], float),
                use_continuity=p.get("use_continuity", True),
                alternative=p.get("alternative", "two-sided"),
                method=p.get("method", "auto"),
            )
        )
    if kind == "mannwhitneyu_legacy":
        return mannwhitneyu_legacy(i["x"], i["y"])
    if kind == "ttest_ind":
        r = scipy.stats.ttest_ind(
            np.asarray(i["x"], float), np.asarray(i["y"], float),
            equal_var=p.get("equal_var", True), alternative=p.get("alternative", "two-sided"),
        )
        return {"statistic": float(r.statistic), "pvalue": float(r.pvalue), "df": float(r.df)}
    if kind == "ks_2samp":
        return _test(
            scipy.stats.ks_2samp(
                np.asarray(i["x"], float), np.asarray(i["y"], float),
                alternative=p.get("alternative", "two-sided"), method=p.get("method", "auto"),
            )
        )
    if kind == "ks_2samp_legacy":
        return ks_2samp_legacy(i["x"], i["y"])
    if kind == "savgol_filter":
        y = scipy.signal.savgol_filter(np.asarray(i["x"], float), p["window_length"], p["polyorder"], mode=p.get("mode", "interp"))
        return {"y": y.tolist()}
    if kind == "elastic_net":
        return {"params": elastic_net(i["X"], i["y"], p).params.tolist()}
    if kind == "ols":
        X = np.asarray(i["X"], float)
        if p.get("add_constant", True):
            X = sm.add_constant(X, has_constant="add")
        return {"params": sm.OLS(np.asarray(i["y"], float), X).fit().params.tolist()}
    if kind == "pca_pc1":
        return pca_pc1(i["X"])
    if kind == "fano":
        return fano(i["counts"], p.get("ddof", 0))
    if kind == "fano_trials":
        per_trial = [fano(trial, p.get("ddof", 0))["ff_mean"] for trial in i["spikes"]]
        return {"ff_per_trial": per_trial, "ff_mean": float(np.mean(per_trial)), "ff_sd": float(np.std(per_trial))}
    if kind == "error_metrics":
        return error_metrics(i["target"], i["pred"])
    if kind == "nrmse_summary":
        per = [error_metrics(t, q)["nrmse_range"] for t, q in zip(i["targets"], i["preds"])]
        return {"nrmse_range": per, "mean": float(np.mean(per)), "sd": float(np.std(per, ddof=p.get("sd_ddof", 0)))}
    raise ValueError(f"unknown kind {kind!r}")
