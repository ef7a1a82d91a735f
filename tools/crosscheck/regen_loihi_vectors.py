#!/usr/bin/env python3
"""Recomputes the expected outputs of tests/vectors/loihi/brian2loihi_* (spikes.csv, trace.csv) with
brian2-loihi from each folder's inputs (params.json, weights.csv, input_spikes.csv,
input_weights.csv) and compares them with the committed files, byte for byte. `--write` overwrites
the files instead. (The lava-nc folders, paper_params and bias_mixed: regen_lava_vectors.py.)

    $(tools/venv.sh loihi) tools/crosscheck/regen_loihi_vectors.py [--write] [FOLDER ...]
"""
import json
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import regen  # noqa: E402
from brian2loihi_simulate import simulate  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2] / "tests" / "vectors" / "loihi"




def outputs(folder):
    p = json.loads((folder / "params.json").read_text())
    if any(p["bias_mant"]) or p["weight_exp"] != 0 or p["num_weight_bits"] != 8 or p["num_delay_bits"] != 0:
        sys.exit(f"{folder}: only bias 0, weight_exp 0, 8 weight bits and no delay bits map onto brian2-loihi")
    params = {
        "decay_u": p["D_u"], "decay_v": p["D_v"], "vth_mant": p["threshold_mant"],
        "refractory": p["refractory_delay"], "weight_exp": 0,
    }
    w = regen.columns(folder / "weights.csv", int)
    s = regen.columns(folder / "input_spikes.csv", int)
    g = regen.columns(folder / "input_weights.csv", int)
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


if __name__ == "__main__":
    regen.main(__doc__, sorted(ROOT.glob("brian2loihi_*")), outputs)
