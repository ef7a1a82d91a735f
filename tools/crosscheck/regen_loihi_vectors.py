#!/usr/bin/env python3
"""Recomputes the expected outputs of tests/vectors/loihi/brian2loihi_* (spikes.csv, trace.csv) with
brian2-loihi from each folder's inputs (params.json, weights.csv, input_spikes.csv,
input_weights.csv) and compares them with the committed files, byte for byte. `--write` overwrites
the files instead. (The lava-nc folders, paper_params and bias_mixed, are not recomputed here:
docs/crosscheck.md says why.)

    $(tools/venv.sh loihi) tools/crosscheck/regen_loihi_vectors.py [--write] [FOLDER ...]
"""
import argparse
import csv
import json
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from brian2loihi_simulate import simulate  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2] / "tests" / "vectors" / "loihi"


def columns(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([int(r[k]) for r in rows], dtype=np.int64) for k in (rows[0].keys() if rows else [])}


def outputs(folder):
    p = json.loads((folder / "params.json").read_text())
    if any(p["bias_mant"]) or p["weight_exp"] != 0 or p["num_weight_bits"] != 8 or p["num_delay_bits"] != 0:
        sys.exit(f"{folder}: only bias 0, weight_exp 0, 8 weight bits and no delay bits map onto brian2-loihi")
    params = {
        "decay_u": p["D_u"], "decay_v": p["D_v"], "vth_mant": p["threshold_mant"],
        "refractory": p["refractory_delay"], "weight_exp": 0,
    }
    w = columns(folder / "weights.csv")
    s = columns(folder / "input_spikes.csv")
    g = columns(folder / "input_weights.csv")
    n = p["n_neurons"]
    (s_step, s_n), (t, tn, u, v) = simulate(
        n, params, p["n_steps"],
        (w["pre"], w["post"], w["weight_mantissa"]),
        (p["n_generators"], s["generator"], s["step"], g["generator"], g["post"], g["weight_mantissa"]),
        record=range(n),
    )
    spikes = "step,neuron\n" + "".join(f"{a},{b}\n" for a, b in zip(s_step.tolist(), s_n.tolist()))
    trace = "step,neuron,u,v\n" + "".join(
        f"{a},{b},{c},{d}\n" for a, b, c, d in zip(t.tolist(), tn.tolist(), u.tolist(), v.tolist())
    )
    return {"spikes.csv": spikes, "trace.csv": trace}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help="overwrite the committed files")
    ap.add_argument("folders", nargs="*", help="default: tests/vectors/loihi/brian2loihi_*")
    a = ap.parse_args()
    folders = [pathlib.Path(f) for f in a.folders] or sorted(ROOT.glob("brian2loihi_*"))
    differ = 0
    for folder in folders:
        for name, text in outputs(folder).items():
            path = folder / name
            if a.write:
                path.write_text(text)
                print(f"wrote {path}")
            elif path.read_text() == text:
                print(f"{path}: identical")
            else:
                differ += 1
                print(f"{path}: DIFFERS")
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
