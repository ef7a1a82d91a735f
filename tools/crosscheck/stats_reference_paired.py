"""The reference value of the paired-test, confidence-interval, FDR and p-floor case kinds
(`wilcoxon`, `ttest_rel`, `welch_ci`, `paired_ci`, `fdr_bh`, `min_p_wilcoxon`,
`min_p_mannwhitney`; schema: tests/vectors/stats/README.md), computed by scipy. Used by
regen_paired_fdr_vectors.py (the committed vectors) and stats_cases.py (the live cross-check);
the older kinds are in stats_reference.py.

JSON has no NaN or inf: a non-finite output is written as `null`, and a `null` among the p-values
of `fdr_bh` is a missing test (NaN). `evaluate` returns the `expected` object of a case,
`meta(kind, params, inputs)` the informational fields that go with it.
"""
import math

import numpy as np
import scipy.stats

KINDS = ("wilcoxon", "ttest_rel", "welch_ci", "paired_ci", "fdr_bh", "min_p_wilcoxon", "min_p_mannwhitney")


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None


def _wilcoxon_call(x, y, alternative, method="auto"):
    return scipy.stats.wilcoxon(
        np.asarray(x, float), np.asarray(y, float),
        zero_method="wilcox", correction=False, alternative=alternative, method=method,
    )


def wilcoxon_method(x, y):
    """The computation scipy 1.17's method='auto' runs (scipy/stats/_wilcoxon.py): asymptotic for
    more than 50 pairs; otherwise exact without ties among the non-zero |d| and without zeros, a
    permutation test over all 2^n sign flips with ties or zeros up to 13 pairs, asymptotic above."""
    d = np.asarray(x, float) - np.asarray(y, float)
    n = len(d)
    if n > 50:
        return "asymptotic"
    nonzero = np.abs(d[d != 0])
    has_ties = len(np.unique(nonzero)) < len(nonzero)
    n_zero = int(np.count_nonzero(d == 0))
    if not (has_ties or n_zero > 0):
        return "exact"
    return "permutation" if n <= 13 else "asymptotic"


def wilcoxon_forced(x, y, alternative, method):
    """The same test with `method` given explicitly: the check that `wilcoxon_method` names the
    computation scipy's `auto` actually ran (its p-value must be the same)."""
    m = scipy.stats.PermutationMethod() if method == "permutation" else method
    return _wilcoxon_call(x, y, alternative, m)


def fdr_bh(p):
    """scipy's BH adjustment of the finite p-values (scipy refuses NaN); a missing value (None)
    stays missing and does not count in m."""
    finite = [v for v in p if v is not None]
    adjusted = iter(scipy.stats.false_discovery_control(np.asarray(finite, float), method="bh").tolist()
                    if finite else [])
    return [None if v is None else float(next(adjusted)) for v in p]


def evaluate(kind, params, inputs):
    """The `expected` object of one case."""
    p, i = params or {}, inputs
    alternative = p.get("alternative", "two-sided")
    if kind == "wilcoxon":
        r = _wilcoxon_call(i["x"], i["y"], alternative)
        return {"statistic": _num(r.statistic), "pvalue": _num(r.pvalue)}
    if kind == "ttest_rel":
        r = scipy.stats.ttest_rel(np.asarray(i["x"], float), np.asarray(i["y"], float), alternative=alternative)
        return {"statistic": _num(r.statistic), "pvalue": _num(r.pvalue), "df": _num(r.df)}
    if kind in ("welch_ci", "paired_ci"):
        x, y = np.asarray(i["x"], float), np.asarray(i["y"], float)
        if kind == "welch_ci":
            r = scipy.stats.ttest_ind(x, y, equal_var=False)
            estimate = np.mean(x) - np.mean(y)
        else:
            r = scipy.stats.ttest_rel(x, y)
            estimate = np.mean(x - y)
        ci = r.confidence_interval(p.get("confidence", 0.95))
        return {"estimate": _num(estimate), "low": _num(ci.low), "high": _num(ci.high), "df": _num(r.df)}
    if kind == "fdr_bh":
        return {"p_adjusted": fdr_bh(i["p"])}
    if kind == "min_p_wilcoxon":
        # Completely separated: n distinct positive differences, the exact null distribution.
        n = i["n_pairs"]
        r = _wilcoxon_call(np.arange(1.0, n + 1), np.zeros(n), "two-sided", "exact")
        return {"pvalue": _num(r.pvalue)}
    if kind == "min_p_mannwhitney":
        n1, n2 = i["n1"], i["n2"]
        r = scipy.stats.mannwhitneyu(np.arange(float(n1)), 100.0 + np.arange(float(n2)), method="exact")
        return {"pvalue": _num(r.pvalue)}
    raise ValueError(f"unknown kind {kind!r}")


def meta(kind, params, inputs):
    """Informational fields: for `wilcoxon` the computation scipy's `auto` chose."""
    if kind == "wilcoxon":
        return {"method_used": wilcoxon_method(inputs["x"], inputs["y"])}
    return {}
