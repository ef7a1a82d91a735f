#!/usr/bin/env python3
"""Builds tests/vectors/stats/paired_fdr.json: the Wilcoxon signed-rank, paired t, Welch and paired
confidence-interval, Benjamini-Hochberg and p-floor cases, with their inputs (chosen edge cases and
draws from a fixed seed, made here) and the values scipy gives for them
(stats_reference_paired.py). By default it rebuilds every case and compares it with the committed
file (inputs identical, expected values by the README's rule); `--write` rewrites the file, in
cases.json's layout.

    $(tools/venv.sh stats) tools/crosscheck/regen_paired_fdr_vectors.py [--write]

For every `wilcoxon` case the computation scipy's `auto` chose (`meta.method_used`) is confirmed by
calling scipy again with that method forced: the p-values must be identical.
"""
import argparse
import json
import pathlib
import sys
import warnings

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import stats_reference  # noqa: E402
import stats_reference_paired as ref  # noqa: E402
from regen_stats_expected import dump, max_err  # noqa: E402

PATH = pathlib.Path(__file__).resolve().parents[2] / "tests" / "vectors" / "stats" / "paired_fdr.json"
SEED = 20261215
ALTS = ["two-sided", "less", "greater"]
TOL = 1e-10


def r6(a):
    """Six decimals keep the file short; the values stay generic (no accidental ties)."""
    return [float(v) for v in np.round(np.asarray(a, float), 6)]


def build():
    rng = np.random.default_rng(SEED)
    cases = []

    def add(cid, kind, params, inputs, note):
        cases.append({"id": cid, "kind": kind, "params": params, "inputs": inputs, "tol": TOL, "note": note})

    def wil(cid, x, y, alt, note):
        add(cid, "wilcoxon",
            {"alternative": alt, "zero_method": "wilcox", "correction": False, "method": "auto"},
            {"x": [float(v) for v in x], "y": [float(v) for v in y]}, note)

    # --- Wilcoxon signed-rank ---
    for n in range(1, 21):
        alt = ALTS[n % 3]
        x = rng.normal(0, 1, n)
        y = x - rng.normal(rng.uniform(-1, 1), 1, n)
        wil(f"wilcoxon_exact_n{n:02d}_{alt}", r6(x), r6(y), alt, "continuous differences, no ties or zeros: exact")
    for n in (30, 50):
        x = rng.normal(0, 1, n)
        wil(f"wilcoxon_exact_n{n}", r6(x), r6(x - rng.normal(0.4, 1, n)), "two-sided", "largest exact sizes")
    wil("wilcoxon_separated_n03", [1, 2, 3], [0, 0, 0], "two-sided", "complete separation: 2/2^3 = 0.25")
    wil("wilcoxon_separated_n12_less", [-v for v in range(1, 13)], [0] * 12, "less", "all negative: 1/2^12")
    wil("wilcoxon_centre_clipped", [1, -2, -3, 4], [0] * 4, "two-sided", "r+ = n(n+1)/4: 2 min(sf, cdf) > 1, clipped to 1")
    for alt in ALTS:
        wil(f"wilcoxon_single_pair_{alt}", [1.5], [0.5], alt, "one pair, d = 1")
    for n in range(2, 14):
        alt = ALTS[n % 3]
        x = rng.integers(0, 4, n)
        y = rng.integers(0, 4, n)
        y[0] = x[0]  # at least one zero, so never the exact branch
        wil(f"wilcoxon_perm_ties_zeros_n{n:02d}_{alt}", x, y, alt, "integers 0..3, a zero and mostly ties: permutation test")
    for n in (4, 7, 10, 13):
        d = rng.choice([-3.0, -1.0, 1.0, 2.0, 3.0], n)
        wil(f"wilcoxon_perm_ties_only_n{n:02d}", d, np.zeros(n), "two-sided", "ties without zeros, permutation test")
    for n in (5, 9, 13):
        d = r6(rng.normal(0.8, 1, n))
        d[0] = d[2] = 0.0
        wil(f"wilcoxon_perm_zeros_only_n{n:02d}", d, np.zeros(n), "greater", "two zeros, no ties, permutation test")
    for n in (2, 5, 13, 14, 30, 60):
        v = r6(rng.normal(0, 1, n))
        wil(f"wilcoxon_all_zero_n{n:02d}", v, v, "two-sided",
            "every difference zero: p = 1 up to 13 pairs, NaN (null) above")
    for n in (14, 20, 33, 50):
        alt = ALTS[n % 3]
        x = rng.integers(0, 6, n)
        y = rng.integers(0, 5, n)
        wil(f"wilcoxon_asym_ties_zeros_n{n}_{alt}", x, y, alt, "ties and zeros, 13 < n <= 50: asymptotic")
    for n in (51, 70, 200):
        x = rng.integers(0, 8, n)
        y = rng.integers(0, 7, n)
        wil(f"wilcoxon_asym_ties_n{n}", x, y, "two-sided", "n > 50 with ties and zeros: asymptotic")
    for n in (51, 80, 300):
        x = rng.normal(0, 1, n)
        wil(f"wilcoxon_asym_n{n}", r6(x), r6(x - rng.normal(0.3, 1, n)), ALTS[n % 3], "n > 50, continuous: asymptotic")
    x = rng.normal(0, 1, 200)
    wil("wilcoxon_asym_n200_tiny_p", r6(x), r6(x - rng.normal(1.5, 1, 200)), "two-sided", "p about 1e-30")

    # --- paired t ---
    for n in (2, 3, 5, 8, 13, 20, 50):
        alt = ALTS[n % 3]
        x = rng.normal(0, 2, n)
        add(f"ttest_rel_n{n:02d}_{alt}", "ttest_rel", {"alternative": alt},
            {"x": r6(x), "y": r6(0.7 * x + rng.normal(0.5, 1, n))}, "correlated pairs")
    x = rng.normal(0, 1, 40)
    add("ttest_rel_tiny_p", "ttest_rel", {"alternative": "two-sided"},
        {"x": r6(x), "y": r6(x - 2 + rng.normal(0, 0.5, 40))}, "p about 1e-20")
    add("ttest_rel_integer_ties", "ttest_rel", {"alternative": "greater"},
        {"x": [3.0, 1.0, 4.0, 1.0, 5.0, 2.0, 2.0], "y": [2.0, 1.0, 3.0, 0.0, 5.0, 1.0, 3.0]}, "integer data")
    add("ttest_rel_constant_shift", "ttest_rel", {"alternative": "two-sided"},
        {"x": [3.0, 4.0, 5.0], "y": [1.0, 2.0, 3.0]}, "every difference 2: t = +inf (null), p = 0")
    add("ttest_rel_identical", "ttest_rel", {"alternative": "two-sided"},
        {"x": [1.0, 2.0, 4.0], "y": [1.0, 2.0, 4.0]}, "every difference 0: t = 0/0 (null), p NaN (null), df 2")

    # --- confidence intervals ---
    for kind, label in (("welch_ci", "welch"), ("paired_ci", "paired")):
        for n, conf in ((2, 0.95), (3, 0.9), (5, 0.99), (8, 0.5), (13, 0.95), (20, 0.999), (60, 0.8)):
            x = rng.normal(1, 1.5, n)
            y = (0.6 * x if kind == "paired_ci" else 0) + rng.normal(0, 1, n if kind == "paired_ci" else n + 3)
            add(f"{label}_ci_n{n:02d}_c{conf}", kind, {"confidence": conf}, {"x": r6(x), "y": r6(y)},
                f"{label} interval, confidence {conf}")
        add(f"{label}_ci_identical", kind, {"confidence": 0.95},
            {"x": [2.0, 2.0, 5.0], "y": [2.0, 2.0, 5.0]},
            "identical samples")
        add(f"{label}_ci_identical_constant", kind, {"confidence": 0.95},
            {"x": [1.0, 1.0], "y": [1.0, 1.0]}, "identical constant samples: se 0, the interval (0, 0)")
        add(f"{label}_ci_constant_shift", kind, {"confidence": 0.95},
            {"x": [3.0, 3.0, 3.0], "y": [1.0, 1.0, 1.0]}, "zero variance: the interval is the point (2, 2)")
        add(f"{label}_ci_n02_equal_values", kind, {"confidence": 0.95},
            {"x": [1.0, 1.0], "y": [0.25, 0.75]}, "n = 2 with two equal values")
        add(f"{label}_ci_confidence_0", kind, {"confidence": 0.0},
            {"x": [1.0, 2.5, 4.0], "y": [0.5, 0.5, 2.0]}, "confidence 0: the interval is (estimate, estimate)")
    add("welch_ci_n1", "welch_ci", {"confidence": 0.95}, {"x": [1.0], "y": [2.0, 3.0, 5.0]},
        "one value: NaN variance, NaN (null) bounds, df replaced by 1")
    add("paired_ci_n1", "paired_ci", {"confidence": 0.95}, {"x": [1.0], "y": [2.0]},
        "one pair: df 0, NaN (null) bounds")
    add("welch_ci_unequal_sizes_var", "welch_ci", {"confidence": 0.95},
        {"x": r6(rng.normal(0, 0.3, 4)), "y": r6(rng.normal(2, 5, 40))}, "very unequal variances and sizes: df near 3")

    # --- Benjamini-Hochberg ---
    def bh(cid, p, note):
        add(cid, "fdr_bh", {"method": "bh"}, {"p": p}, note)

    bh("fdr_bh_ties_zero_one", [0.01, 0.01, 0.04, 0.0, 1.0, 1.0, 0.5], "ties, p = 0 and p = 1")
    bh("fdr_bh_with_nan", [0.2, None, 0.001, 0.03, None, 0.03, 1.0], "null = NaN: left out of m, null in the output")
    bh("fdr_bh_single", [0.3], "one value: unchanged")
    bh("fdr_bh_single_finite", [None, 0.04], "one finite value: unchanged")
    bh("fdr_bh_empty", [], "no values")
    bh("fdr_bh_all_equal", [0.2] * 6, "every p equal")
    bh("fdr_bh_all_nan", [None, None], "nothing to adjust")
    bh("fdr_bh_two", [0.04, 0.01], "two values")
    p = np.concatenate([10 ** -rng.uniform(0, 12, 60), rng.uniform(0, 1, 40)])
    rng.shuffle(p)
    bh("fdr_bh_m100_tiny", [float(v) for v in p], "100 p-values, 60 log-uniform down to 1e-12")
    p = rng.integers(0, 21, 30) / 20.0
    bh("fdr_bh_grid_ties", [float(v) for v in p], "p on a grid of 0.05: many ties, zeros and ones")

    # --- p floors ---
    for n in list(range(1, 21)) + [30, 50]:
        add(f"min_p_wilcoxon_n{n:02d}", "min_p_wilcoxon", {}, {"n_pairs": n},
            "scipy: exact two-sided p of n distinct positive differences")
    for n1, n2 in ((1, 1), (1, 5), (2, 2), (3, 3), (2, 9), (4, 6), (8, 8), (5, 12), (10, 10)):
        add(f"min_p_mannwhitney_{n1}v{n2}", "min_p_mannwhitney", {}, {"n1": n1, "n2": n2},
            "scipy: exact two-sided p of completely separated samples")

    for c in cases:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            c["expected"] = ref.evaluate(c["kind"], c["params"], c["inputs"])
            m = ref.meta(c["kind"], c["params"], c["inputs"])
            if c["kind"] == "wilcoxon":
                forced = ref.wilcoxon_forced(c["inputs"]["x"], c["inputs"]["y"], c["params"]["alternative"],
                                             m["method_used"])
                p, q = c["expected"]["pvalue"], ref._num(forced.pvalue)
                if p != q:
                    sys.exit(f"{c['id']}: auto gave p = {p}, method {m['method_used']} gave {q}")
        if m:
            c["meta"] = m
        # Key order as cases.json: expected after inputs.
        c_order = ["id", "kind", "params", "inputs", "expected", "tol", "note", "meta"]
        c.update({k: c.pop(k) for k in c_order if k in c})
    meta = {
        "schema_version": 1,
        "reference": stats_reference.versions(),
        "generator": "tools/crosscheck/regen_paired_fdr_vectors.py",
        "seed": SEED,
        "default_rel_tol": TOL,
        "n_cases": len(cases),
        "null": "a non-finite value (NaN or +-inf) in expected; a missing p-value (NaN) in fdr_bh inputs",
    }
    return {"meta": meta, "cases": cases}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help="rewrite the committed file")
    a = ap.parse_args()
    doc = build()
    if a.write:
        PATH.write_text(dump(doc) + "\n")
        print(f"wrote {PATH}: {len(doc['cases'])} cases ({doc['meta']['reference']})")
        return
    old = json.loads(PATH.read_text())
    old_cases = {c["id"]: c for c in old["cases"]}
    identical, failed = 0, 0
    for c in doc["cases"]:
        o = old_cases.pop(c["id"], None)
        if o is None or o["inputs"] != c["inputs"] or o.get("params") != c["params"]:
            print(f"{c['id']}: inputs differ from the committed file")
            failed += 1
            continue
        err = max_err(c["expected"], o["expected"])
        if err == 0.0:
            identical += 1
        else:
            ok = err <= c["tol"]
            failed += not ok
            print(f"{c['id']}: max relative error {err:.3g} ({'within' if ok else 'ABOVE'} tol {c['tol']:g})")
    for cid in old_cases:
        print(f"{cid}: in the committed file only")
        failed += 1
    n = len(doc["cases"])
    print(f"{identical} of {n} cases identical, {n - identical - failed} within their tolerance, {failed} failed "
          f"({doc['meta']['reference']})")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
