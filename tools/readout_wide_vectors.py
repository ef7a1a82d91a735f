"""Regenerates tests/vectors/readout/wide.json: numpy's lstsq on count designs wider than tall.

    $(ANISO_VENV_DIR=... tools/venv.sh stats) tools/readout_wide_vectors.py [OUT_DIR]

The designs are X = [1 | C/10] with C the bin counts of `trials` trials (rows t·bins + i) and
`neurons` neurons, more columns than rows, as the representation reservoir of networks larger
than the paper's; the counts are stored as one character per count ('0'..'9', 'a' = 10) in
(trial, neuron, bin) order, the layout of `features::Binned`. Everything comes from fixed seeds
of numpy's default_rng; the expected values are whatever the installed numpy computes. See
tests/vectors/readout/README.md for the schema.
"""
import json
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
DIGITS = "0123456789a"


def random_counts(rng, trials, neurons, bins, rate):
    """Counts of 10-step forward windows of Bernoulli(rate) trains."""
    train = rng.random((trials, neurons, bins + 9)) < rate
    c = np.cumsum(np.concatenate([np.zeros((trials, neurons, 1)), train], axis=2), axis=2)
    return (c[:, :, 10:10 + bins] - c[:, :, 0:bins]).astype(int)


def structured(rng, trials, neurons, bins, rate):
    """Silent neurons (every 9th), a copy of neuron 3 (neuron 7), trial 1 silent, trial 2 a repeat
    of trial 0, bins 10..19 of trial 3 equal to its bin 9."""
    c = random_counts(rng, trials, neurons, bins, rate)
    c[:, 4::9, :] = 0
    c[:, 7, :] = c[:, 3, :]
    c[1] = 0
    c[2] = c[0]
    c[3, :, 10:20] = c[3, :, 9:10]
    return c


def dependent(rng, trials, neurons, bins, rate):
    """Trial 3 is quiet: all zero but a few bins, some of them exact combinations of others
    (row = row_a + row_b − zero row, row = 2·row_a − zero row, a midpoint of two rows)."""
    c = random_counts(rng, trials, neurons, bins, rate)
    c[3] = 0
    c[3, 1, 0] = 1             # row a
    c[3, 2, 1] = 1             # row b
    c[3, 1, 2] = c[3, 2, 2] = 1  # a + b − 0
    c[3, 1, 3] = 2             # 2a − 0
    c[3, 5, 4], c[3, 6, 4] = 1, 3
    c[3, 5, 5], c[3, 6, 5] = 3, 1
    c[3, 5, 6], c[3, 6, 6] = 2, 2  # midpoint of the two above
    c[3, 9, 7], c[3, 12, 7] = 4, 1  # an independent sparse row
    return c


def ill_conditioned(rng, trials, neurons, bins, rate, n):
    """Trial 3 is quiet but for bins 0..n, rows r_0..r_n nearly dependent with the quiet row r_*:
    neuron g (g < n) counts 1 in bin g and 10 in bin g + 1, neuron n counts 1 in bin n. With
    v_g = (−1/10)^g and v_* = −Σ v_g, Σ v·row is 0 on the intercept and every neuron but n, where
    it is (−1/10)^n: σ_min ≈ 10^-(n+1)/‖v‖ while the rows stay linearly independent (full row
    rank). The other trials are random counts."""
    c = random_counts(rng, trials, neurons, bins, rate)
    c[3] = 0
    for g in range(n):
        c[3, g, g], c[3, g, g + 1] = 1, 10
    c[3, n, n] = 1
    return c


def design(c):
    trials, neurons, bins = c.shape
    x = np.ones((trials * bins, neurons + 1))
    for t in range(trials):
        x[t * bins:(t + 1) * bins, 1:] = c[t].T / 10.0
    return x


def targets(rng, n, bins, count):
    u = (np.arange(n) % bins) / bins * 2 * np.pi
    cols = []
    for t in range(count):
        a, b, c = rng.uniform(0.1, 0.5, 3)
        cols.append(c + a * np.sin(u + t) + b * np.cos(2 * u + 0.3 * t) + 0.05 * rng.standard_normal(n))
    return np.stack(cols, axis=1)


def encode(c):
    return {"trials": c.shape[0], "neurons": c.shape[1], "bins": c.shape[2], "bin_steps": 10,
            "counts": "".join(DIGITS[v] for v in c.reshape(-1))}


def group_means(x, y):
    """Each row's mean target over the rows equal to it: X·β exactly when the distinct rows of X
    are linearly independent (the projection on range(X) is then the identity on them)."""
    _, group = np.unique(x, axis=0, return_inverse=True)
    group = group.reshape(-1)
    sums = np.zeros((group.max() + 1, y.shape[1]))
    np.add.at(sums, group, y)
    return sums[group] / np.bincount(group)[group][:, None]


def case(cid, name, c, rcond, path, note, seed, exact=False):
    x = design(c)
    bins = c.shape[2]
    y = targets(np.random.default_rng(seed), x.shape[0], bins, 3)
    beta, _, rank, s = np.linalg.lstsq(x, y, rcond=rcond)
    rank = int(rank)
    extra = {}
    if exact:
        # numpy's lstsq is accurate only to about eps·κ(X)·‖Y‖ here: the exact fitted values are
        # the group means, and numpy's distance from them (relative to each target's range) is
        # recorded.
        want = group_means(x, y)
        extra["exact"] = [[float(v) for v in r] for r in want]
        extra["numpy_vs_exact"] = float(np.max(np.abs(x @ beta - want) / np.ptp(y, axis=0)))
    return {
        "id": cid, "note": note, "path": path, "rcond": rcond, "design": name,
        "inputs": {"Y": [[float(v) for v in r] for r in y]},
        "expected": {"fitted": [[float(v) for v in r] for r in x @ beta], "rank": rank, **extra},
        "meta": {"s_max": float(s[0]), "s_min_kept": float(s[rank - 1]),
                 "s_next": float(s[rank]) if rank < len(s) else None,
                 "frobenius": float(np.linalg.norm(x))},
    }


def main():
    out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "tests/vectors/readout"
    rng = np.random.default_rng(7)
    plain = random_counts(rng, 4, 800, 50, 0.04)
    rep = structured(rng, 5, 700, 40, 0.04)
    dep = dependent(rng, 4, 600, 50, 0.04)
    # Drawn after the three above, so that their counts do not change.
    ill = ill_conditioned(rng, 4, 300, 50, 0.04, 6)
    cut_one = ill_conditioned(rng, 4, 300, 50, 0.04, 9)
    s = np.linalg.svd(design(plain), compute_uv=False)
    # Half the ratio of the smallest to the largest singular value: numpy keeps them all, but
    # the certificate's margin (2·rcond·‖X‖_F) is not met, so the SVD fallback must run.
    near = float(s[-1] / s[0] / 2)
    # The widest relative gap in the spectrum: numpy cuts the singular values below it.
    k = int(np.argmax(s[1:-1] / s[2:])) + 1
    cut = float(np.sqrt(s[k] * s[k + 1]) / s[0])
    cases = [
        case("full_row_rank", "plain", plain, 1e-10, "gram_rows",
             "4 trials × 50 bins, 800 neurons: 200 distinct rows, 801 columns", 1),
        case("repeated_rows", "structured", rep, 1e-10, "gram_rows",
             "silent neurons, a duplicated neuron, a silent trial, a repeated trial, repeated bins", 2),
        case("dependent_rows", "dependent", dep, 1e-10, "gram_null",
             "a quiet trial whose rows include exact integer and half-integer combinations of others", 3),
        case("fallback_keeps_all", "plain", plain, near, "tsqr_svd",
             "rcond = s_min / (2 s_max): every singular value kept, but below the certificate's margin", 4),
        case("fallback_cuts", "plain", plain, cut, "tsqr_svd",
             "rcond in the widest gap of the spectrum: numpy cuts the singular values below it", 5),
        case("ill_conditioned", "ill_conditioned", ill, 1e-10, "cond_rows",
             "full row rank with s_min/s_max ~ 5e-9: below what the Gram certificate resolves, "
             "above numpy's cutoff with room for the preconditioned certificate", 6, exact=True),
        case("ill_conditioned_cut", "cut_one", cut_one, 1e-10, "tsqr_svd",
             "the same chain one factor 1000 longer: s_min/s_max ~ 5e-12 < rcond, numpy cuts it, "
             "both certificates must refuse", 7),
    ]
    doc = {"meta": {"generator": "tools/readout_wide_vectors.py", "numpy": np.__version__,
                    "rcond_semantics": "singular values <= rcond * s_max are cut (numpy.linalg.lstsq)",
                    "counts": "one character per count, '0'..'9' and 'a' = 10, (trial, neuron, bin) order"},
           "designs": {"plain": encode(plain), "structured": encode(rep), "dependent": encode(dep),
                       "ill_conditioned": encode(ill), "cut_one": encode(cut_one)},
           "cases": cases}
    (out / "wide.json").write_text(json.dumps(doc, separators=(",", ":")) + "\n")
    for c in cases:
        print(c["id"], c["design"], "rank", c["expected"]["rank"], "rcond", c["rcond"], c["meta"])


if __name__ == "__main__":
    main()
