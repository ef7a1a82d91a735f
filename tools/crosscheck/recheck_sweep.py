#!/usr/bin/env python3
"""Recomputes a sweep's statistics with scipy from its per-seed tables, and checks its sentences.

    recheck_sweep.py DIR [DIR ...]

DIR is the artifact directory of a `sweep[NAME]` stage (data/cache/sweep-NAME/<key>/). From
`sweep.parquet` (one value per point, seed, network, metric) this recomputes every comparison of
`sweep_summary.parquet` by the rules SWEEPS.md prints: silent chains and interpolating
representation fits left out of the measures, p-value metrics on log10, paired by seed with
`scipy.stats.wilcoxon` (a point against the default point, the last point against the first, pool
against reservoir), unpaired with `scipy.stats.mannwhitneyu` (anisotropic against random), identical
samples p = 1 and outside the family, and `scipy.stats.false_discovery_control` over the rest. The
same for a locations study (`locations_seeds.parquet`: rho against 0 and against the random
network) and its read-out over K locations (`locations_readout.parquet`: against the locations
alone, far against adjacent). Every p and q must equal the stage's within 1e-9 relative, and every
q quoted in a claim of a difference in `section.md` (rises, falls, differs) must be below 0.05.
Prints one line per directory; exits 1 on the first disagreement.
"""

import math
import re
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
from scipy import stats

LEVEL = 0.05
ACTIVITY = {"silent", "spikes_per_neuron_trial", "active_fraction"}
NETWORK = {"synapses", "out_degree_EE"}
LOG10 = {"levene_p"}


def is_flag(metric):
    return metric.startswith("interpolating_")


def is_drive(metric):
    """The drive of a size rule (drive.parquet, the weights' rounding): described, never tested."""
    return metric.startswith("drive_") or metric == "weight_rounding_error_max"


def is_measure(metric):
    return not (metric in ACTIVITY or metric in NETWORK or is_flag(metric) or is_drive(metric))


def close(a, b):
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= 1e-9 * max(abs(a), abs(b)) + 1e-12


def paired(pairs):
    """(p, identical, n) of the finite pairs, by the stage's rule."""
    pairs = [(x, y) for x, y in pairs if math.isfinite(x) and math.isfinite(y)]
    if not pairs:
        return math.nan, False, 0
    x = np.array([p[0] for p in pairs])
    y = np.array([p[1] for p in pairs])
    if np.all(x == y):
        return 1.0, True, len(pairs)
    return float(stats.wilcoxon(x, y).pvalue), False, len(pairs)


def unpaired(x, y):
    x = np.array([v for v in x if math.isfinite(v)])
    y = np.array([v for v in y if math.isfinite(v)])
    if len(x) == 0 or len(y) == 0:
        return math.nan, False, 0
    both = np.concatenate([x, y])
    if np.all(both == both[0]):
        return 1.0, True, len(x)
    return float(stats.mannwhitneyu(x, y, alternative="two-sided").pvalue), False, len(x)


def bh(comparisons):
    """q for every (p, identical) in order: BH over the tested, non-identical ones."""
    idx = [i for i, (p, ident) in enumerate(comparisons) if math.isfinite(p) and not ident]
    q = [math.nan] * len(comparisons)
    if idx:
        qs = stats.false_discovery_control([comparisons[i][0] for i in idx], method="bh")
        for i, v in zip(idx, qs):
            q[i] = float(v)
    for i, (p, ident) in enumerate(comparisons):
        if ident:
            q[i] = 1.0
    return q


def fail(msg):
    print(f"recheck: {msg}", file=sys.stderr)
    sys.exit(1)


def check_table(what, expected, got):
    """expected: key -> (p, q); got: key -> (p, q) from the stage."""
    if set(expected) != set(got):
        missing = sorted(set(expected) ^ set(got))[:5]
        fail(f"{what}: the stage's comparisons differ from the recomputed ones, e.g. {missing}")
    for k in expected:
        (pe, qe), (pg, qg) = expected[k], got[k]
        if not (close(pe, pg) and close(qe, qg)):
            fail(f"{what} {k}: scipy p = {pe}, q = {qe}; the stage p = {pg}, q = {qg}")
    return len(expected)


def sweep_comparisons(d):
    long = pq.read_table(d / "sweep.parquet").to_pylist()
    summary = pq.read_table(d / "sweep_summary.parquet").to_pylist()
    silent = {(r["point"], r["seed"], r["network"]) for r in long
              if r["metric"] == "silent" and r["value"] == 1.0}
    interp = {(r["point"], r["seed"], r["network"], r["metric"][len("interpolating_"):])
              for r in long if is_flag(r["metric"]) and r["value"] == 1.0}
    values = {}
    for r in long:
        m = r["metric"]
        chain = (r["point"], r["seed"], r["network"])
        v = r["value"]
        if is_measure(m) and (chain in silent or
                              (m.startswith("nrmse_") and chain + (m[len("nrmse_"):],) in interp)):
            v = math.nan
        if m in LOG10:
            v = math.log10(v) if v > 0 else (math.nan if math.isnan(v) else -math.inf)
        values.setdefault((r["point"], r["network"], m, r["convention"]), {})[r["seed"]] = v
    points = sorted({k[0] for k in values})
    with_default = {r["point"] for r in summary if r["vs_default_test"]}
    default = [p for p in points if p not in with_default] if with_default else []
    default = default[0] if len(default) == 1 else None
    keys, comps = [], []

    def add(key, p_ident):
        keys.append(key)
        comps.append(p_ident[:2])

    for (point, net, m, conv), vals in sorted(values.items()):
        if is_flag(m) or is_drive(m):
            continue
        def pairs_with(other):
            o = values.get(other)
            if o is None:
                return None
            return [(v, o.get(s, math.nan)) for s, v in sorted(vals.items())]
        if default is not None and point != default:
            pw = pairs_with((default, net, m, conv))
            if pw is not None:
                add((point, net, m, conv, "vs_default"), paired(pw))
        if net == "anisotropic" and (point, "random", m, conv) in values:
            other = values[(point, "random", m, conv)]
            add((point, net, m, conv, "vs_random"),
                unpaired([vals[s] for s in sorted(vals)], [other[s] for s in sorted(other)]))
        if m.endswith("_pool"):
            pw = pairs_with((point, net, m[: -len("_pool")] + "_reservoir", conv))
            if pw is not None:
                add((point, net, m, conv, "vs_reservoir"), paired(pw))
        if point == points[-1] and len(points) > 1:
            pw = pairs_with((points[0], net, m, conv))
            if pw is not None:
                add((point, net, m, conv, "trend"), paired(pw))
    q = bh(comps)
    expected = {k: (c[0], qq) for k, c, qq in zip(keys, comps, q)}
    got = {}
    for r in summary:
        for f in ["vs_default", "vs_random", "vs_reservoir", "trend"]:
            if r[f + "_test"]:
                got[(r["point"], r["network"], r["metric"], r["convention"], f)] = (
                    r[f + "_p"], r[f + "_q"])
    return check_table("sweep_summary.parquet", expected, got)


def locations_comparisons(d):
    seeds = pq.read_table(d / "locations_seeds.parquet").to_pylist()
    summary = pq.read_table(d / "locations_summary.parquet").to_pylist()
    rho = {}
    for r in seeds:
        rho.setdefault(r["network"], []).append(r["spearman_rho"])
    keys, comps = [], []
    for net in [n for n in ["anisotropic", "random"] if n in rho]:
        keys.append((net, "vs_zero"))
        comps.append(paired([(v, 0.0) for v in rho[net]])[:2])
    if "anisotropic" in rho and "random" in rho:
        keys.append(("anisotropic", "vs_random"))
        comps.append(unpaired(rho["anisotropic"], rho["random"])[:2])
    q = bh(comps)
    expected = {k: (c[0], qq) for k, c, qq in zip(keys, comps, q)}
    got = {}
    for r in summary:
        for f in ["vs_zero", "vs_random"]:
            if r[f + "_test"]:
                got[(r["network"], f)] = (r[f + "_p"], r[f + "_q"])
    return check_table("locations_summary.parquet", expected, got)


def readout_comparisons(d):
    rows = pq.read_table(d / "locations_readout.parquet").to_pylist()
    summary = pq.read_table(d / "locations_readout_summary.parquet").to_pylist()
    acc = {}
    for r in rows:
        k = (r["network"], r["set"], r["locations_k"], r["readout"], r["seed"])
        a = acc.setdefault(k, [0.0, 0.0, 0, False])
        a[0] += r["nrmse"]
        a[1] += r["nrmse_alone"]
        a[2] += 1
        a[3] |= r["silent"]
    means = {k: ((math.nan, math.nan) if a[3] else (a[0] / a[2], a[1] / a[2]))
             for k, a in acc.items()}
    groups = sorted({k[:4] for k in means})
    keys, comps = [], []
    for (net, s, k, readout) in groups:
        if k < 2:
            continue
        seeds_here = sorted(x[4] for x in means if x[:4] == (net, s, k, readout))
        keys.append((net, s, k, readout, "vs_alone"))
        comps.append(paired([means[(net, s, k, readout, sd)] for sd in seeds_here])[:2])
        if s == "far":
            adj = (net, "adjacent", k, readout)
            keys.append((net, s, k, readout, "far_vs_adjacent"))
            comps.append(paired([(means[(net, s, k, readout, sd)][0],
                                  means.get(adj + (sd,), (math.nan,))[0]) for sd in seeds_here])[:2])
    q = bh(comps)
    expected = {k: (c[0], qq) for k, c, qq in zip(keys, comps, q)}
    got = {}
    for r in summary:
        for f in ["vs_alone", "far_vs_adjacent"]:
            if r[f + "_test"]:
                got[(r["network"], r["set"], r["locations_k"], r["readout"], f)] = (
                    r[f + "_p"], r[f + "_q"])
    return check_table("locations_readout_summary.parquet", expected, got)


CLAIM = re.compile(r"(rises|falls) from|— differs at|^differs from|\*\*holds\*\*|ρ differs from")
Q = re.compile(r"q (?:=|≤) ([0-9.e+-]+)")


def clauses(line):
    """The clauses of a sentence: split at "; " outside parentheses."""
    out, depth, start = [], 0, 0
    for i, c in enumerate(line):
        if c == "(":
            depth += 1
        elif c == ")":
            depth -= 1
        elif c == ";" and depth == 0:
            out.append(line[start:i].strip())
            start = i + 1
    out.append(line[start:].strip())
    return out


def check_claims(d):
    text = (d / "section.md").read_text()
    claims = 0
    for line in text.splitlines():
        if not line.startswith("- "):
            continue
        for clause in clauses(line[2:]):
            if not CLAIM.search(clause) or clause.startswith("no point"):
                continue
            qs = [float(q) for q in Q.findall(clause)]
            if not qs:
                fail(f"{d}: a claim of a difference without its q: {clause[:160]}")
            for q in qs:
                claims += 1
                if not q < LEVEL:
                    fail(f"{d}: a claim of a difference quotes q = {q}: {clause[:160]}")
    return claims


def main(dirs):
    for d in map(Path, dirs):
        n = sweep_comparisons(d)
        if (d / "locations_seeds.parquet").exists():
            n += locations_comparisons(d)
        if (d / "locations_readout.parquet").exists():
            n += readout_comparisons(d)
        claims = check_claims(d)
        print(f"{d}: {n} comparisons equal scipy's; {claims} claims of a difference, each at q < {LEVEL}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    main(sys.argv[1:])
