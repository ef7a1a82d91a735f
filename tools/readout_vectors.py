"""Regenerates tests/vectors/readout/*.json: read-out fits computed with numpy and statsmodels.

    $(ANISO_VENV_DIR=... tools/venv.sh stats) tools/readout_vectors.py [OUT_DIR]

OUT_DIR defaults to tests/vectors/readout. Everything is built from fixed seeds (numpy's PCG64),
so the inputs are reproducible; the expected values are numpy's / statsmodels' (versions recorded
in each file's "meta"). See tests/vectors/readout/README.md for the schema.
"""
import json
import pathlib
import sys

import numpy as np
import scipy
import statsmodels
import statsmodels.api as sm

ROOT = pathlib.Path(__file__).resolve().parent.parent
RCOND = 1e-10


def meta(**extra):
    return {
        "generator": "tools/readout_vectors.py",
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "statsmodels": statsmodels.__version__,
        **extra,
    }


def rows(a):
    return [[float(v) for v in r] for r in np.asarray(a)]


def counts_design(rng, trials, bins, neurons, rate, silent_every=0, silent_trials=()):
    """Bin means k/10 of sparse binary trains (10-step forward windows), intercept first."""
    x = np.zeros((trials * bins, neurons + 1))
    x[:, 0] = 1.0
    for j in range(neurons):
        if silent_every and j % silent_every == silent_every - 1:
            continue
        phase = rng.uniform(0, 2 * np.pi)
        for t in range(trials):
            if t in silent_trials:
                continue
            s = np.arange(bins + 9)
            p = rate * (1 + 0.8 * np.sin(phase + 2 * np.pi * s / bins))
            train = (rng.random(bins + 9) < p).astype(float)
            for b in range(bins):
                x[t * bins + b, j + 1] = train[b:b + 10].sum() / 10.0
    return x


def smooth_targets(n, bins, count, seed):
    rng = np.random.default_rng(seed)
    u = (np.arange(n) % bins) / bins * 2 * np.pi
    cols = []
    for t in range(count):
        a, b, c = rng.uniform(0.1, 0.5, 3)
        cols.append(c + a * np.sin(u + t) + b * np.cos(2 * u + 0.3 * t))
    return np.stack(cols, axis=1)


def lstsq_fitted(x, y, rcond=RCOND):
    beta, _, rank, _ = np.linalg.lstsq(x, y, rcond=rcond)
    return x @ beta, int(rank), beta


def lstsq_cases():
    cases = []
    rng = np.random.default_rng(1)
    # Silent, duplicated and summed columns: rank deficient in known ways (QR of the columns).
    x = counts_design(rng, 3, 100, 60, 0.15)
    x[:, 5] = 0.0
    x[:, 9] = x[:, 3]
    x[:, 20] = x[:, 11] + x[:, 12]
    cases.append(("structured_columns", x, "qr", "silent column 5, column 9 = column 3, column 20 = 11 + 12"))
    # Four of six trials silent: 2·40 + 1 distinct rows < 121 columns (QR of the rows).
    x = counts_design(rng, 6, 40, 120, 0.2, silent_trials=(1, 2, 4, 5))
    cases.append(("silent_trials_wide", x, "qr_rows", "trials 1, 2, 4, 5 silent: 81 distinct rows, 121 columns"))
    # One silent trial of six: repeated rows merged with weights, still tall (QR of the columns).
    x = counts_design(rng, 6, 40, 30, 0.2, silent_every=7, silent_trials=(3,))
    cases.append(("silent_trial_tall", x, "qr", "trial 3 silent: 201 distinct rows, 31 columns, silent neurons"))
    # A singular value at the cutoff: only the SVD can decide (the certificate must fail).
    x = counts_design(rng, 3, 100, 40, 0.15)
    noise = np.random.default_rng(4).random(x.shape[0]) - 0.5
    x[:, 30] = x[:, 31] + 1e-9 * noise
    cases.append(("near_cutoff", x, "svd", "column 30 = column 31 + 1e-9 noise: a singular value 1.4 x the cutoff rcond * s_max, below the certificate's margin"))
    out = []
    for i, (cid, x, path, note) in enumerate(cases):
        bins = 100 if x.shape[0] == 300 else 40
        y = smooth_targets(x.shape[0], bins, 3, 10 + i)
        fitted, rank, beta = lstsq_fitted(x, y)
        s = np.linalg.svd(x, compute_uv=False)
        out.append({
            "id": cid, "note": note, "rcond": RCOND, "path": path,
            "inputs": {"X": rows(x), "Y": rows(y)},
            "expected": {"fitted": rows(fitted), "rank": rank, "params": rows(beta.T)},
            "meta": {"s_max": float(s[0]), "s_min_kept": float(s[rank - 1]),
                     "s_next": float(s[rank]) if rank < len(s) else None},
        })
    return {"meta": meta(rcond_semantics="singular values <= rcond * s_max are cut (numpy.linalg.lstsq)"),
            "cases": out}


def elastic_net_cases():
    rng = np.random.default_rng(2)
    x = counts_design(rng, 3, 100, 40, 0.12, silent_every=9)
    y = smooth_targets(x.shape[0], 100, 11, 20)
    y[:, 1] = 0.3  # a constant target
    out = []
    for cid, alpha, l1_wt, maxiter in [("paper_penalties", 0.001, 0.05, 50), ("lasso_mixed_convergence", 0.01, 0.9, 100)]:
        params = []
        for t in range(y.shape[1]):
            r = sm.OLS(y[:, t], x).fit_regularized(method="elastic_net", alpha=alpha, L1_wt=l1_wt,
                                                  maxiter=maxiter, cnvrg_tol=1e-10, zero_tol=1e-8, refit=False)
            params.append([float(v) for v in r.params])
        out.append({"id": cid, "params": {"alpha": alpha, "L1_wt": l1_wt, "maxiter": maxiter,
                                          "cnvrg_tol": 1e-10, "zero_tol": 1e-8},
                    "expected": {"params": params}})
    return {"meta": meta(call="sm.OLS(y, X).fit_regularized(method='elastic_net', ..., refit=False), one call per target"),
            "inputs": {"X": rows(x), "Y": rows(y)}, "cases": out}


def bin_means(spikes, trials, steps, neurons, bin_steps, n_bins):
    train = np.zeros((trials, neurons, steps))
    for t, s, n in spikes:
        train[t, n, s] = 1.0
    return np.stack([train[:, :, i:i + bin_steps].mean(axis=2) for i in range(n_bins)], axis=2)


def design(binned, trials):
    blocks = [np.hstack([np.ones((binned.shape[2], 1)), binned[t].T]) for t in trials]
    return np.vstack(blocks)


def nrmse(target, pred):
    return float(np.sqrt(np.mean((target - pred) ** 2)) / (target.max() - target.min()))


def cell_case(cid, seed, trials, steps, n_res, n_pool, silent, note):
    rng = np.random.default_rng(seed)
    bin_steps, n_bins = 10, steps - 9
    spikes = {}
    for name, neurons, rate in [("reservoir", n_res, 0.06), ("pool", n_pool, 0.3)]:
        phase = rng.uniform(0, 2 * np.pi, neurons)
        triples = []
        for t in range(trials):
            if name == "reservoir" and t in silent:
                continue
            for s in range(steps):
                p = rate * (1 + 0.9 * np.sin(phase + 2 * np.pi * s / steps))
                for n in np.nonzero(rng.random(neurons) < p)[0]:
                    triples.append((t, s, int(n)))
        spikes[name] = triples
    u = np.arange(n_bins) / n_bins * 2 * np.pi
    outputs = [0.4 + 0.1 * o + 0.05 * np.sin(u * (1 + o % 3) + o) for o in range(6)]
    test_trial, gen_trials = trials - 1, trials - 1
    opts = {"alpha": 0.001, "L1_wt": 0.05, "maxiter": 50, "cnvrg_tol": 1e-10, "zero_tol": 1e-8}
    cells = []
    for task, train in [("representation", list(range(trials))), ("generalisation", list(range(gen_trials)))]:
        for readout, neurons in [("reservoir", n_res), ("pool", n_pool)]:
            b = bin_means(spikes[readout], trials, steps, neurons, bin_steps, n_bins)
            x, x_test = design(b, train), design(b, [test_trial])
            y = np.stack([np.tile(o, len(train)) for o in outputs], axis=1)
            if task == "generalisation" and readout == "reservoir":
                method = "elastic_net"
                beta = np.stack([sm.OLS(y[:, o], x).fit_regularized(method="elastic_net", refit=False, **opts).params
                                 for o in range(y.shape[1])], axis=1)
                rank = None
            else:
                method = "lstsq"
                beta, _, rank, _ = np.linalg.lstsq(x, y, rcond=RCOND)
                rank = int(rank)
            pred = x_test @ beta
            cells.append({"task": task, "readout": readout, "method": method, "rank": rank,
                          "predictions": rows(pred.T),
                          "nrmse": [nrmse(outputs[o], pred[:, o]) for o in range(len(outputs))]})
    return {"id": cid, "note": note,
            "settings": {"trials": trials, "record_steps": steps, "bin_steps": bin_steps, "n_bins": n_bins,
                         "test_trial": test_trial, "generalisation_train_trials": gen_trials,
                         "lstsq_rcond": RCOND, "elastic_net": opts},
            "inputs": {"reservoir_neurons": n_res, "pool_neurons": n_pool,
                       "reservoir_spikes": spikes["reservoir"], "pool_spikes": spikes["pool"],
                       "outputs": rows(outputs)},
            "expected": cells}


def cell_cases():
    return {"meta": meta(binning="mean of the 0/1 train over steps i..i+9", nrmse="RMSE / (max - min) of the target"),
            "cases": [
                cell_case("plain", 5, 6, 60, 40, 6, (), "6 trials, 40 reservoir neurons, 6 pool neurons"),
                cell_case("silent_trials", 6, 6, 60, 200, 6, (1, 2, 3),
                          "reservoir trials 1-3 silent: fewer distinct rows than columns in representation"),
            ]}


def main():
    out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "tests/vectors/readout"
    out.mkdir(parents=True, exist_ok=True)
    for name, make in [("lstsq", lstsq_cases), ("elastic_net", elastic_net_cases), ("cells", cell_cases)]:
        path = out / f"{name}.json"
        path.write_text(json.dumps(make(), separators=(",", ":")) + "\n")
        print(f"wrote {path} ({path.stat().st_size // 1024} KiB)")


if __name__ == "__main__":
    main()
