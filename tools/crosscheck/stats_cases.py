#!/usr/bin/env python3
"""Random statistics cases with live scipy / statsmodels expected values, in the schema of
tests/vectors/stats/cases.json, for `aniso stats-cases` to recompute (tests/testsuite/crosscheck_stats.rs).

    $(tools/venv.sh stats) tools/crosscheck/stats_cases.py --seed 1 --per-family 200 --out cases.json

The paired-test, interval and FDR families (`wilcoxon_*`, `ttest_rel`, `welch_ci`, `paired_ci`,
`fdr_bh`) take their reference values from stats_reference_paired.py, the others from
stats_reference.py.

Every family draws its sizes, locations, scales, tie structure and parameters from one numpy
`default_rng(seed)` stream of its own, so a family's cases do not depend on the others. A draw whose
reference output is not finite (e.g. every value of a Levene group equal) is replaced by the next
draw; the count of such redraws is written to `meta.redraws`.
"""
import argparse
import json
import math
import pathlib
import sys
import warnings

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import stats_reference  # noqa: E402
import stats_reference_paired  # noqa: E402

ALTERNATIVES = ["two-sided", "less", "greater"]
# Tolerances of the open vectors (tests/vectors/stats/README.md).
TOL_TEST, TOL_FIT = 1e-10, 1e-9


def sample(rng, n, ties):
    """n values: continuous normal, or (ties) integers from a small range."""
    if ties:
        return rng.integers(0, int(rng.integers(2, 12)), size=n).astype(float)
    return rng.normal(rng.normal(0, 2), rng.uniform(0.2, 5), size=n)


def two_samples(rng, lo, hi, ties):
    n1, n2 = (int(v) for v in rng.integers(lo, hi + 1, size=2))
    x = sample(rng, n1, ties)
    y = sample(rng, n2, ties) + (0 if ties else rng.normal(0, 1))
    return x, y


def ttest(rng, equal_var):
    x, y = two_samples(rng, 2, 80, ties=False)
    return "ttest_ind", {"equal_var": equal_var, "alternative": str(rng.choice(ALTERNATIVES))}, {"x": x, "y": y}, TOL_TEST


def levene(rng, center):
    k = int(rng.integers(2, 6))
    ties = rng.random() < 0.3
    samples = [sample(rng, int(rng.integers(3, 61)), ties) * rng.uniform(0.5, 3) for _ in range(k)]
    return "levene", {"center": center}, {"samples": samples}, TOL_TEST


def mwu_modern(rng, ties):
    x, y = two_samples(rng, 1, 60, ties)
    if not ties and rng.random() < 0.2 and min(len(x), len(y)) <= 20:
        method = str(rng.choice(["exact", "asymptotic"]))
    else:
        method = "auto"
    params = {
        "alternative": str(rng.choice(ALTERNATIVES)),
        "method": method,
        "use_continuity": bool(rng.random() < 0.8),
    }
    return "mannwhitneyu", params, {"x": x, "y": y}, TOL_TEST


def mwu_legacy(rng, ties):
    x, y = two_samples(rng, 1, 150, ties)
    return "mannwhitneyu_legacy", {}, {"x": x, "y": y}, TOL_TEST


def ks_exact(rng):
    x, y = two_samples(rng, 5, 300, ties=rng.random() < 0.3)
    params = {"alternative": str(rng.choice(ALTERNATIVES)), "method": str(rng.choice(["auto", "exact"]))}
    return "ks_2samp", params, {"x": x, "y": y}, TOL_TEST


def ks_legacy(rng):
    x, y = two_samples(rng, 5, 300, ties=rng.random() < 0.3)
    return "ks_2samp_legacy", {}, {"x": x, "y": y}, TOL_TEST


def fano(rng):
    rows, cols = int(rng.integers(5, 41)), int(rng.integers(10, 201))
    rates = rng.uniform(0, 3, size=rows) * (rng.random(rows) > 0.1)
    counts = rng.poisson(rates[:, None], size=(rows, cols)).astype(float)
    params = {"ddof": int(rng.integers(0, 2)), "skip_zero_mean": True}
    return "fano", params, {"counts": counts}, TOL_TEST


def elastic_net(rng):
    n, p = int(rng.integers(20, 61)), int(rng.integers(2, 7))
    X = rng.normal(size=(n, p))
    if rng.random() < 0.5:
        X[:, 0] = 1.0  # a penalised constant column, as the paper's fit has
    y = X @ rng.normal(0, 1.5, size=p) + rng.normal(0, rng.uniform(0.1, 2), size=n)
    l1 = float(rng.choice([0.0, 1.0, rng.uniform(0.01, 1.0)], p=[0.15, 0.15, 0.7]))
    params = {
        "alpha": float(10 ** rng.uniform(-4, -0.5)),
        "L1_wt": l1,
        "maxiter": 50,
        "cnvrg_tol": 1e-10,
        "zero_tol": 1e-8,
        "refit": False,
    }
    return "elastic_net", params, {"X": X, "y": y}, TOL_FIT


def paired_sizes(rng, lo):
    """n for the signed-rank families: 30 % up to 13 (exact or permutation), 45 % 14..50 (exact
    or asymptotic), 25 % 51..120 (always asymptotic)."""
    ranges = [(lo, 13), (14, 50), (51, 120)]
    a, b = ranges[int(rng.choice(3, p=[0.3, 0.45, 0.25]))]
    return int(rng.integers(a, b + 1))


def wilcoxon_no_ties(rng):
    n = paired_sizes(rng, 1)
    x = rng.normal(rng.normal(0, 2), rng.uniform(0.2, 5), size=n)
    y = x - rng.normal(rng.normal(0, 0.7), rng.uniform(0.2, 3), size=n)
    params = {"alternative": str(rng.choice(ALTERNATIVES)), "zero_method": "wilcox", "correction": False, "method": "auto"}
    return "wilcoxon", params, {"x": x, "y": y}, TOL_TEST


def wilcoxon_ties_zeros(rng):
    # From 2 pairs: scipy's permutation test refuses a single pair with a zero difference.
    n = paired_sizes(rng, 2)
    k = int(rng.integers(2, 9))
    x = rng.integers(0, k, size=n) * rng.choice([1.0, 0.5])
    y = rng.integers(0, k, size=n) + float(rng.choice([0, 0, 1]))
    params = {"alternative": str(rng.choice(ALTERNATIVES)), "zero_method": "wilcox", "correction": False, "method": "auto"}
    return "wilcoxon", params, {"x": x, "y": y}, TOL_TEST


def paired_normal(rng):
    n = int(rng.integers(2, 81))
    x = rng.normal(rng.normal(0, 2), rng.uniform(0.2, 5), size=n)
    y = rng.uniform(-1, 1) * x + rng.normal(rng.normal(0, 1), rng.uniform(0.1, 3), size=n)
    return x, y


def ttest_rel(rng):
    x, y = paired_normal(rng)
    return "ttest_rel", {"alternative": str(rng.choice(ALTERNATIVES))}, {"x": x, "y": y}, TOL_TEST


def confidence(rng):
    return float(rng.choice([0.8, 0.9, 0.95, 0.99, round(float(rng.uniform(0.5, 0.999)), 4)]))


def welch_ci(rng):
    x, y = two_samples(rng, 2, 80, ties=False)
    return "welch_ci", {"confidence": confidence(rng)}, {"x": x, "y": y}, TOL_TEST


def paired_ci(rng):
    x, y = paired_normal(rng)
    return "paired_ci", {"confidence": confidence(rng)}, {"x": x, "y": y}, TOL_TEST


def fdr_bh(rng):
    m = int(rng.integers(1, 61))
    p = np.where(rng.random(m) < 0.5, rng.uniform(0, 1, m), 10 ** -rng.uniform(0, 15, m))
    repeat = rng.random(m) < 0.2  # ties: copies of an earlier value
    for i in np.flatnonzero(repeat[1:]) + 1:
        p[i] = p[rng.integers(0, i)]
    p[rng.random(m) < 0.05] = 0.0
    p[rng.random(m) < 0.05] = 1.0
    # A missing test is null (NaN); scipy sees only the others (stats_reference_paired.fdr_bh).
    values = [None if rng.random() < 0.1 else float(v) for v in p]
    return "fdr_bh", {"method": "bh"}, {"p": values}, TOL_TEST


FAMILIES = {
    "ttest_student": lambda r: ttest(r, True),
    "ttest_welch": lambda r: ttest(r, False),
    "levene_mean": lambda r: levene(r, "mean"),
    "levene_median": lambda r: levene(r, "median"),
    "mwu_modern_no_ties": lambda r: mwu_modern(r, False),
    "mwu_modern_ties": lambda r: mwu_modern(r, True),
    "mwu_legacy_no_ties": lambda r: mwu_legacy(r, False),
    "mwu_legacy_ties": lambda r: mwu_legacy(r, True),
    "ks_exact": ks_exact,
    "ks_legacy": ks_legacy,
    "fano": fano,
    "elastic_net": elastic_net,
    "wilcoxon_no_ties": wilcoxon_no_ties,
    "wilcoxon_ties_zeros": wilcoxon_ties_zeros,
    "ttest_rel": ttest_rel,
    "welch_ci": welch_ci,
    "paired_ci": paired_ci,
    "fdr_bh": fdr_bh,
}


def plain(v):
    """numpy arrays and scalars as JSON lists and numbers."""
    if isinstance(v, dict):
        return {k: plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    if isinstance(v, np.ndarray):
        return plain(v.tolist())
    if isinstance(v, np.generic):
        return v.item()
    return v


def finite(v):
    return all(x is None or (isinstance(x, (int, float)) and math.isfinite(x)) for x in _flat(v))


def _flat(v):
    if isinstance(v, dict):
        for x in v.values():
            yield from _flat(x)
    elif isinstance(v, list):
        for x in v:
            yield from _flat(x)
    else:
        yield v


def generate(seed, per_family):
    cases, redraws = [], 0
    for index, (family, draw) in enumerate(FAMILIES.items()):
        rng = np.random.default_rng([seed, index])
        k = 0
        while k < per_family:
            kind, params, inputs, tol = draw(rng)
            inputs = plain(inputs)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                reference = stats_reference_paired if kind in stats_reference_paired.KINDS else stats_reference
                expected = plain(reference.evaluate(kind, params, inputs))
            # The paired module writes a non-finite output as null; a draw needs finite values.
            if not finite(expected) or (reference is stats_reference_paired and None in _flat(expected)
                                        and kind != "fdr_bh"):
                redraws += 1
                continue
            meta = {"family": family}
            if reference is stats_reference_paired:
                meta.update(stats_reference_paired.meta(kind, params, inputs))
            cases.append({
                "id": f"{family}_{k:03d}", "kind": kind, "params": params, "inputs": inputs,
                "expected": expected, "tol": tol, "meta": meta,
            })
            k += 1
    meta = {
        "schema_version": 1,
        "reference": f"computed live with {stats_reference.versions()}",
        "seed": seed,
        "per_family": per_family,
        "families": list(FAMILIES),
        "redraws": redraws,
        "n_cases": len(cases),
    }
    return {"meta": meta, "cases": cases}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--per-family", type=int, default=200)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    doc = generate(a.seed, a.per_family)
    pathlib.Path(a.out).write_text(json.dumps(doc))
    m = doc["meta"]
    print(f"{m['n_cases']} cases ({len(FAMILIES)} families x {a.per_family}, {m['redraws']} redraws), {m['reference']} -> {a.out}")


if __name__ == "__main__":
    main()
