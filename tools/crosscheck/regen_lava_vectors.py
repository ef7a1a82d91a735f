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
import json
import pathlib
import sys

import numpy as np
from scipy.sparse import csr_matrix

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import regen  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2] / "tests" / "vectors" / "loihi"
FOLDERS = ["paper_params", "bias_mixed"]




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
    w = regen.columns(folder / "weights.csv", int)
    groups = [np.ones(len(w["post"]), bool)] if np.all(w["weight_mantissa"] % 2 == 0) else [
        w["weight_mantissa"] > 0, w["weight_mantissa"] < 0,
    ]
    for keep in groups:
        W = csr_matrix((w["weight_mantissa"][keep], (w["post"][keep], w["pre"][keep])), shape=(n, n))
        s = Sparse(weights=W)
        lif.s_out.connect(s.s_in)
        s.a_out.connect(lif.a_in)
    fired = regen.columns(folder / "input_spikes.csv", int)
    data = np.zeros((n_gen, steps))
    data[fired["generator"], fired["step"]] = 1
    gen = RingBuffer(data=data)
    g = regen.columns(folder / "input_weights.csv", int)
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


if __name__ == "__main__":
    regen.main(__doc__, [ROOT / f for f in FOLDERS], outputs)
