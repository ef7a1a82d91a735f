#!/usr/bin/env python3
"""Recomputes the expected outputs of the lava-nc vectors tests/vectors/loihi/{paper_params,bias_mixed}
(spikes.csv, trace.csv) with lava-nc 0.10.0's bit-accurate LIF (PyLifModelBitAcc, Loihi1SimCfg
fixed_pt) from each folder's inputs (params.json, weights.csv, input_spikes.csv, input_weights.csv)
and compares them with the committed files, byte for byte. `--write` overwrites the files instead.

lava-nc 0.10 needs Python 3.10; `tools/venv.sh lava` builds that environment (from a python3.10 on
PATH or under ~/.pyenv/versions/).

    $(tools/venv.sh lava) tools/crosscheck/regen_lava_vectors.py [--write] [FOLDER ...]

The network in lava: one LIF process (du = the lava register D_u − 1, lava adds 1; dv = D_v;
per-neuron bias mantissa and exponent; vth = vThMant), the recurrent weights in Sparse processes
(one mixed-sign process when every weight is even, as lava would otherwise drop the lowest bit of
mixed-sign weights; else one excitatory and one inhibitory process), the generators as a RingBuffer
whose column k holds the spikes fired at our step k (lava time step k + 1), into a Sparse process.
lava has no refractory period, so only refractoryDelay 1 folders are computed here.
"""
import argparse
import csv
import json
import pathlib
import sys

import numpy as np
from scipy.sparse import csr_matrix

ROOT = pathlib.Path(__file__).resolve().parents[2] / "tests" / "vectors" / "loihi"
FOLDERS = ["paper_params", "bias_mixed"]


def columns(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([int(r[k]) for r in rows], dtype=np.int64) for k in rows[0].keys()}


def outputs(folder):
    from lava.magma.core.run_conditions import RunSteps
    from lava.magma.core.run_configs import Loihi1SimCfg
    from lava.proc.io.source import RingBuffer
    from lava.proc.lif.process import LIF
    from lava.proc.monitor.process import Monitor
    from lava.proc.sparse.process import Sparse

    p = json.loads((folder / "params.json").read_text())
    if p["refractory_delay"] != 1 or p["weight_exp"] != 0 or p["num_delay_bits"] != 0:
        sys.exit(f"{folder}: lava's bit-accurate LIF has no refractory period, weight exponent or delay here")
    n, steps, n_gen = p["n_neurons"], p["n_steps"], p["n_generators"]
    lif = LIF(
        shape=(n,), u=0, v=0, du=p["lava_du_register"], dv=p["lava_dv_register"],
        bias_mant=np.array(p["bias_mant"]), bias_exp=np.array(p["bias_exp"]), vth=p["threshold_mant"],
    )
    w = columns(folder / "weights.csv")
    groups = [np.ones(len(w["post"]), bool)] if np.all(w["weight_mantissa"] % 2 == 0) else [
        w["weight_mantissa"] > 0, w["weight_mantissa"] < 0,
    ]
    procs = []
    for keep in groups:
        W = csr_matrix((w["weight_mantissa"][keep], (w["post"][keep], w["pre"][keep])), shape=(n, n))
        s = Sparse(weights=W)
        lif.s_out.connect(s.s_in)
        s.a_out.connect(lif.a_in)
        procs.append(s)
    fired = columns(folder / "input_spikes.csv")
    data = np.zeros((n_gen, steps))
    data[fired["generator"], fired["step"]] = 1
    gen = RingBuffer(data=data)
    g = columns(folder / "input_weights.csv")
    inp = Sparse(weights=csr_matrix((g["weight_mantissa"], (g["post"], g["generator"])), shape=(n, n_gen)))
    gen.s_out.connect(inp.s_in)
    inp.a_out.connect(lif.a_in)
    monitors = {}
    for var in ("u", "v", "s_out"):
        m = Monitor()
        m.probe(getattr(lif, var), steps)
        monitors[var] = m
    lif.run(condition=RunSteps(num_steps=steps), run_cfg=Loihi1SimCfg(select_tag="fixed_pt"))
    data = {var: np.asarray(m.get_data()[lif.name][var]).reshape(steps, n).astype(np.int64) for var, m in monitors.items()}
    lif.stop()
    step, neuron = np.nonzero(data["s_out"])
    spikes = "step,neuron\n" + "".join(f"{a},{b}\n" for a, b in zip(step.tolist(), neuron.tolist()))
    trace = "step,neuron,u,v\n" + "".join(
        f"{k},{i},{data['u'][k, i]},{data['v'][k, i]}\n" for k in range(steps) for i in range(n)
    )
    return {"spikes.csv": spikes, "trace.csv": trace}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help="overwrite the committed files")
    ap.add_argument("folders", nargs="*", help="default: " + ", ".join(FOLDERS))
    a = ap.parse_args()
    folders = [pathlib.Path(f) for f in a.folders] or [ROOT / f for f in FOLDERS]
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
