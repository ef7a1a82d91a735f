"""brian2-loihi 0.5.2 side of tools/bench.sh: runs the `aniso simulate --backend loihi` input
files in brian2-loihi (numpy code generation, no compiler).

    python brian2_loihi_simulate.py DIR --neurons N --steps K [--input FILE] [--out spikes.parquet]
                                    [--compare OURS.parquet]

DIR holds edges.parquet (source, target, weight), params.toml and input.parquet in the documented
`aniso simulate` schema (docs/cli.md). Prints one JSON line: seconds for the imports, building the
network, `net.run`, and the spike count. With --out, the spikes go to a Parquet file (step, neuron)
sorted by step, then neuron, in `aniso simulate`'s step numbering; with --compare, the JSON says
whether the spikes equal those of an `aniso simulate` output file in steps 0..K (the file may hold
more steps).
"""
import argparse
import json
import os
import sys
import time
import tomllib

t_start = time.perf_counter()
from brian2 import prefs  # noqa: E402  (timed)
from brian2_loihi import (  # noqa: E402
    LoihiNetwork,
    LoihiNeuronGroup,
    LoihiSpikeGeneratorGroup,
    LoihiSpikeMonitor,
    LoihiSynapses,
)

t_import = time.perf_counter() - t_start

import numpy as np  # noqa: E402
import pyarrow as pa  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402


def columns(path, names):
    t = pq.read_table(path, columns=names)
    return [t.column(n).to_numpy() for n in names]


def synapses(source, target, pre, post, w, w_exp, name):
    """Excitatory and inhibitory LoihiSynapses for mixed-sign mantissas (zero weights dropped)."""
    out = []
    for sign_mode, keep in ((2, w > 0), (3, w < 0)):
        if keep.any():
            s = LoihiSynapses(source, target, sign_mode=sign_mode, w_exp=w_exp,
                              name=f"{name}_{sign_mode}")
            s.connect(i=pre[keep].astype(np.int64), j=post[keep].astype(np.int64))
            s.w = w[keep].astype(np.int64)
            out.append(s)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--neurons", type=int, required=True)
    ap.add_argument("--steps", type=int, required=True)
    ap.add_argument("--input", help="input file (default DIR/input.parquet)")
    ap.add_argument("--out")
    ap.add_argument("--compare")
    a = ap.parse_args()
    prefs.codegen.target = "numpy"

    t0 = time.perf_counter()
    with open(os.path.join(a.dir, "params.toml"), "rb") as f:
        p = tomllib.load(f)
    if p.get("bias_mant", 0) != 0:
        sys.exit("brian2_loihi_simulate.py: bias is not supported by LoihiNeuronGroup")
    neurons = LoihiNeuronGroup(
        a.neurons,
        refractory=int(p.get("refractory_delay", 1)),
        threshold_v_mant=int(p["vth_mant"]),
        decay_v=int(p["decay_v_4096"]),
        decay_I=int(p["decay_u_4096"]),
    )
    w_exp = int(p.get("weight_exp", 0))
    t = pq.read_table(os.path.join(a.dir, "edges.parquet"))
    wname = "weight" if "weight" in t.column_names else "weight_mantissa"
    src, tgt, w = (t.column(n).to_numpy() for n in ("source", "target", wname))
    objects = [neurons] + synapses(neurons, neurons, src, tgt, w, w_exp, "recurrent")
    input_path = a.input or os.path.join(a.dir, "input.parquet")
    if os.path.exists(input_path):
        step, neuron, iw = columns(input_path, ["step", "neuron", "weight"])
        # One generator per (neuron, weight, repetition within a step): a Brian spike generator
        # fires at most once per step. A spike fired at aniso step k is given at brian time k+1
        # (brian2-loihi integrates a generator spike in the step of its time stamp).
        gens, gen_of, g_idx, g_time = [], {}, [], []
        seen = {}
        for k, n, ww in zip(step.tolist(), neuron.tolist(), iw.tolist()):
            rep = seen.get((k, n, ww), 0)
            seen[(k, n, ww)] = rep + 1
            key = (n, ww, rep)
            if key not in gen_of:
                gen_of[key] = len(gens)
                gens.append(key)
            g_idx.append(gen_of[key])
            g_time.append(k + 1)
        gen = LoihiSpikeGeneratorGroup(len(gens), g_idx, g_time)
        gen_post = np.array([g[0] for g in gens])
        gen_w = np.array([g[1] for g in gens])
        objects += [gen] + synapses(gen, neurons, np.arange(len(gens)), gen_post, gen_w, w_exp,
                                    "input")
    mon = LoihiSpikeMonitor(neurons)
    net = LoihiNetwork(*objects, mon)
    t_build = time.perf_counter() - t0

    t0 = time.perf_counter()
    net.run(a.steps)
    t_run = time.perf_counter() - t0

    steps = np.round(np.asarray(mon.t_) * 1000).astype(np.int64)
    ids = np.asarray(mon.i, dtype=np.int64)
    order = np.lexsort((ids, steps))
    steps, ids = steps[order], ids[order]
    if a.out:
        pq.write_table(pa.table({
            "step": pa.array(steps, pa.uint32()),
            "neuron": pa.array(ids, pa.uint32()),
        }), a.out)
    result = {}
    if a.compare:
        our_s, our_n = (x.astype(np.int64) for x in columns(a.compare, ["step", "neuron"]))
        keep = our_s < a.steps
        our_s, our_n = our_s[keep], our_n[keep]
        o = np.lexsort((our_n, our_s))
        result["our_spikes"] = int(len(our_n))
        result["identical_spikes"] = bool(
            np.array_equal(our_s[o], steps) and np.array_equal(our_n[o], ids)
        )
    print(json.dumps({
        "edges": int(len(src)),
        "steps": a.steps,
        "import_s": t_import,
        "build_s": t_build,
        "run_s": t_run,
        "spikes": int(len(ids)),
        **result,
    }))


if __name__ == "__main__":
    sys.exit(main())
