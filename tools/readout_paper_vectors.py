"""Regenerates tests/vectors/readout/paper_networks.json: numpy / scipy values of the paper networks'
read-out, computed from the pipeline's own spike artifacts.

    cargo run --release -- --config WS/pipeline.toml run readout_summary   # WS: ensemble off
    $(ANISO_VENV_DIR=... tools/venv.sh stats) tools/readout_paper_vectors.py WS [OUT]

WS is a workspace whose data/cache holds the `spikes[net]`, `trajectories` and `readout[net]`
artifacts of the repository's pipeline.toml (the seed-2 paper networks). OUT defaults to
tests/vectors/readout/paper_networks.json.

From the spikes alone (numpy): bin means, designs, and the three least-squares cells of each
network (`numpy.linalg.lstsq`, rcond from the config) -> test-trial NRMSE per output. The
generalisation reservoir (elastic net, 50 sweeps on 4800 x 3601 per output) would take statsmodels
hours and is not recomputed here. The statistics are recomputed with scipy on the pipeline's own
nrmse.parquet (the numbers it tested): the reservoir-vs-pool t-test and Mann-Whitney U of each
network, and the random-vs-anisotropic t-tests of every cell (readout_summary).
"""
import json
import pathlib
import sys
import tomllib

import numpy as np
import pyarrow.parquet as pq
import scipy
from scipy import stats

ROOT = pathlib.Path(__file__).resolve().parent.parent
NETS = ["anisotropic", "random"]


def artifact(ws, stage_dir, file):
    # The base (paper) variant's current artifact, as recorded by the last run.
    cache = ws / "data" / "cache"
    key = json.loads((cache / ".latest" / stage_dir / "base.json").read_text())["key"]
    return pq.read_table(cache / stage_dir / key / file).to_pydict()


def binned(spikes, trials, steps, neurons, bin_steps, n_bins):
    train = np.zeros((trials, neurons, steps))
    train[np.asarray(spikes["trial"]), np.asarray(spikes["neuron"]), np.asarray(spikes["step"])] = 1.0
    c = np.cumsum(np.concatenate([np.zeros((trials, neurons, 1)), train], axis=2), axis=2)
    return (c[:, :, bin_steps:bin_steps + n_bins] - c[:, :, :n_bins]) / bin_steps


def design(b, trials):
    return np.vstack([np.hstack([np.ones((b.shape[2], 1)), b[t].T]) for t in trials])


def nrmse(t, p):
    return float(np.sqrt(np.mean((t - p) ** 2)) / (t.max() - t.min()))


def mwu_legacy(x, y):
    """scipy < 1.7 mannwhitneyu(x, y) default: U = min(U1, U2), one-sided normal p, tie-corrected."""
    n1, n2 = len(x), len(y)
    ranks = stats.rankdata(np.concatenate([x, y]))
    u1 = n1 * n2 + n1 * (n1 + 1) / 2 - ranks[:n1].sum()
    u2 = n1 * n2 - u1
    _, counts = np.unique(np.concatenate([x, y]), return_counts=True)
    n = n1 + n2
    t = 1 - np.sum(counts ** 3 - counts) / (n ** 3 - n)
    sd = np.sqrt(t * n1 * n2 * (n + 1) / 12.0)
    z = (max(u1, u2) - (n1 * n2 / 2.0 + 0.5)) / sd
    return float(min(u1, u2)), float(stats.norm.sf(abs(z)))


def main():
    ws = pathlib.Path(sys.argv[1])
    out = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else ROOT / "tests/vectors/readout/paper_networks.json"
    cfg = tomllib.loads((ws / "pipeline.toml").read_text())
    p, r = cfg["protocol"], cfg["readout"]
    trials, steps = p["trials"], p["record_steps"]
    bin_steps, n_bins, rcond = r["bin_steps"], r["n_bins"], r["lstsq_rcond"]
    test, gen = r["test_trial"], r["generalisation_train_trials"]
    t = artifact(ws, "trajectories", "targets.parquet")
    outputs = []
    for k in sorted(set(t["trajectory"])):
        idx = [i for i, v in enumerate(t["trajectory"]) if v == k]
        outputs += [np.array([t[d][i] for i in idx]) for d in ("x_m", "y_m", "z_m")]
    result = {"meta": {"generator": "tools/readout_paper_vectors.py", "numpy": np.__version__,
                       "scipy": scipy.__version__, "rcond": rcond}, "networks": {}}
    nrmse_of = {}
    for net in NETS:
        side = cfg["network"][net]["exc_side"]
        window = cfg["pooling"]["window_grid_units"]
        n_pool = 2 * (side // window) ** 2
        cells = {}
        for readout, file, neurons in [("reservoir", "spikes_exc.parquet", side * side),
                                       ("pool", "spikes_pool.parquet", n_pool)]:
            b = binned(artifact(ws, f"spikes-{net}", file), trials, steps, neurons, bin_steps, n_bins)
            for task, train in [("representation", range(trials)), ("generalisation", range(gen))]:
                if task == "generalisation" and readout == "reservoir":
                    continue  # elastic net: see the module docs
                x, x_test = design(b, list(train)), design(b, [test])
                y = np.stack([np.tile(o, len(train)) for o in outputs], axis=1)
                beta, _, rank, _ = np.linalg.lstsq(x, y, rcond=rcond)
                pred = x_test @ beta
                cells[f"{task}_{readout}"] = {"rank": int(rank),
                                              "nrmse": [nrmse(o, pred[:, i]) for i, o in enumerate(outputs)]}
                print(f"{net} {task} {readout}: rank {rank}", flush=True)
        # The pipeline's NRMSEs of every cell, in output order (trajectory, dim): the statistics
        # are recomputed on exactly the numbers the pipeline tested.
        n = artifact(ws, f"readout-{net}", "nrmse.parquet")
        piped = {}
        for i in range(len(n["nrmse"])):
            piped.setdefault(f"{n['task'][i]}_{n['readout'][i]}", []).append(
                ((n["trajectory"][i], "xyz".index(n["dim"][i])), n["nrmse"][i]))
        piped = {k: np.array([v for _, v in sorted(rows)]) for k, rows in piped.items()}
        en, pool = piped["generalisation_reservoir"], piped["generalisation_pool"]
        tt = stats.ttest_ind(en, pool, equal_var=True)
        mw = stats.mannwhitneyu(en, pool, use_continuity=True, alternative="two-sided", method="auto")
        u_legacy, p_legacy = mwu_legacy(en, pool)
        result["networks"][net] = {
            "cells": cells,
            "reservoir_vs_pool": {"ttest_t": float(tt.statistic), "ttest_p": float(tt.pvalue),
                                  "mwu_U_modern": float(mw.statistic), "mwu_p_modern": float(mw.pvalue),
                                  "mwu_U_paper": u_legacy, "mwu_p_paper": p_legacy},
        }
        nrmse_of[net] = piped
    summary = {}
    for cell in nrmse_of["random"]:
        tt = stats.ttest_ind(nrmse_of["random"][cell], nrmse_of["anisotropic"][cell], equal_var=True)
        summary[f"ttest_t_{cell}_random_vs_anisotropic"] = float(tt.statistic)
        summary[f"ttest_p_{cell}_random_vs_anisotropic"] = float(tt.pvalue)
    result["summary"] = summary
    out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
