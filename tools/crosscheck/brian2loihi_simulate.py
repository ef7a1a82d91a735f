#!/usr/bin/env python3
"""brian2-loihi 0.5.2 counterpart of `aniso simulate --backend loihi`: the same options, the same
Parquet and TOML files (docs/cli.md), simulated by the paper authors' Loihi emulator (Brian2, numpy
code generation, no compiler).

    python brian2loihi_simulate.py --edges E.parquet --params P.toml [--input I.parquet] \
        --neurons N --steps S --out spikes.parquet [--record-state S.parquet --record-neurons 0,5,9]

How the files become a brian2-loihi network (docs/crosscheck.md):
- neurons: one `LoihiNeuronGroup` (decay_I = decay_u_4096, decay_v = decay_v_4096,
  threshold_v_mant = vth_mant, refractory = refractory_delay); brian2-loihi has no bias, so a
  non-zero bias is an error;
- edges: positive mantissas in one `LoihiSynapses` with sign_mode 2 (excitatory), negative ones in
  another with sign_mode 3 (inhibitory), w_exp = weight_exp; duplicate rows are separate synapses;
- input: one generator per (neuron, weight, copy) where a step with m rows of that (neuron, weight)
  fires copies 0..m-1; a generator spike "fired at step k" (our convention, integrated at k + 1) is
  given to brian2-loihi at time k + 1, which integrates a generator spike in the step it is stamped;
- state: `--record-state` writes u (brian2-loihi's I) and v after every step of the
  `--record-neurons` (default: all).

`simulate(...)` is the same run as a function, for the script that regenerates the reference vectors.
"""
import argparse
import sys
import tomllib

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

PARAM_KEYS = {"decay_u_4096", "decay_v_4096", "vth_mant", "refractory_delay", "bias_mant", "bias_exp", "weight_exp"}


def read_params(path):
    with open(path, "rb") as f:
        p = tomllib.load(f)
    unknown = set(p) - PARAM_KEYS
    if unknown:
        sys.exit(f"{path}: unknown parameter(s) {sorted(unknown)}")
    if p.get("bias_mant", 0) != 0:
        sys.exit(f"{path}: brian2-loihi has no bias; bias_mant must be 0")
    return {
        "decay_u": int(p["decay_u_4096"]),
        "decay_v": int(p["decay_v_4096"]),
        "vth_mant": int(p["vth_mant"]),
        "refractory": int(p.get("refractory_delay", 1)),
        "weight_exp": int(p.get("weight_exp", 0)),
    }


def simulate(n, params, steps, edges, generators, record=None):
    """Runs brian2-loihi once. `edges` = (source, target, mantissa) arrays; `generators` =
    (n_generators, fired_generator, fired_step, gen_source, gen_target, gen_mantissa) with our step
    convention (fired at k, integrated at k + 1), or None. Returns (spike_steps, spike_neurons) sorted
    by (step, neuron) and, if `record` lists neurons, (steps, neurons, u, v) sorted the same way."""
    from brian2 import prefs
    from brian2_loihi import (
        LoihiNetwork,
        LoihiNeuronGroup,
        LoihiSpikeGeneratorGroup,
        LoihiSpikeMonitor,
        LoihiStateMonitor,
        LoihiSynapses,
    )

    prefs.codegen.target = "numpy"
    group = LoihiNeuronGroup(
        n,
        refractory=params["refractory"],
        threshold_v_mant=params["vth_mant"],
        decay_v=params["decay_v"],
        decay_I=params["decay_u"],
    )
    objects = [group]

    def connect(source, pre, post, w):
        pre, post, w = (np.asarray(a, dtype=np.int64) for a in (pre, post, w))
        for sign_mode, keep in ((2, w > 0), (3, w < 0)):
            if keep.any():
                s = LoihiSynapses(source, group, sign_mode=sign_mode, w_exp=params["weight_exp"])
                s.connect(i=pre[keep], j=post[keep])
                s.w = w[keep]
                objects.append(s)

    connect(group, *edges)
    if generators is not None:
        n_gen, fired, fired_step, g_src, g_tgt, g_w = generators
        if len(fired):
            gen = LoihiSpikeGeneratorGroup(n_gen, np.asarray(fired), np.asarray(fired_step) + 1)
            objects.append(gen)
            connect(gen, g_src, g_tgt, g_w)
    spikes = LoihiSpikeMonitor(group)
    objects.append(spikes)
    if record is not None:
        record = sorted(set(int(i) for i in record))
        mon_u = LoihiStateMonitor(group, "I", record=record)
        mon_v = LoihiStateMonitor(group, "v", record=record)
        objects += [mon_u, mon_v]
    net = LoihiNetwork(*objects)
    net.run(steps)

    s_step = np.rint(np.asarray(spikes.t_) * 1000).astype(np.int64)
    s_n = np.asarray(spikes.i, dtype=np.int64)
    order = np.lexsort((s_n, s_step))
    out = (s_step[order], s_n[order])
    if record is None:
        return out, None
    t = np.rint(np.asarray(mon_v.t_) * 1000).astype(np.int64)
    assert np.array_equal(t, np.rint(np.asarray(mon_u.t_) * 1000).astype(np.int64))
    k = len(record)
    state = (
        np.repeat(t, k),
        np.tile(np.array(record, dtype=np.int64), len(t)),
        np.rint(np.asarray(mon_u.I).T).astype(np.int64).ravel(),
        np.rint(np.asarray(mon_v.v).T).astype(np.int64).ravel(),
    )
    return out, state


def generators_from_rows(step, neuron, weight):
    """Input rows (step, neuron, mantissa; rows add) as generators: one per (neuron, weight, copy)."""
    step, neuron, weight = (np.asarray(a, dtype=np.int64) for a in (step, neuron, weight))
    keys, fired, fired_step = {}, [], []
    counts = {}
    for s, n, w in sorted(zip(step.tolist(), neuron.tolist(), weight.tolist())):
        copy = counts.get((s, n, w), 0)
        counts[(s, n, w)] = copy + 1
        g = keys.setdefault((n, w, copy), len(keys))
        fired.append(g)
        fired_step.append(s)
    g_src = np.arange(len(keys))
    g_tgt = np.array([k[0] for k in keys], dtype=np.int64)
    g_w = np.array([k[1] for k in keys], dtype=np.int64)
    return len(keys), np.array(fired, dtype=np.int64), np.array(fired_step, dtype=np.int64), g_src, g_tgt, g_w


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--edges", required=True)
    ap.add_argument("--params", required=True)
    ap.add_argument("--input")
    ap.add_argument("--neurons", type=int, required=True)
    ap.add_argument("--steps", type=int, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--record-state")
    ap.add_argument("--record-neurons", default="", help="neurons of --record-state (default: all)")
    a = ap.parse_args()
    params = read_params(a.params)
    e = pq.read_table(a.edges)
    wname = "weight" if "weight" in e.column_names else "weight_mantissa"
    edges = tuple(e.column(c).to_numpy() for c in ("source", "target", wname))
    generators = None
    if a.input:
        i = pq.read_table(a.input)
        generators = generators_from_rows(*(i.column(c).to_numpy() for c in ("step", "neuron", "weight")))
    record = None
    if a.record_state:
        record = [int(x) for x in a.record_neurons.split(",") if x != ""] or list(range(a.neurons))
    (s_step, s_n), state = simulate(a.neurons, params, a.steps, edges, generators, record)
    pq.write_table(pa.table({"step": pa.array(s_step, pa.uint32()), "neuron": pa.array(s_n, pa.uint32())}), a.out)
    if state is not None:
        t, n, u, v = state
        pq.write_table(
            pa.table({
                "step": pa.array(t, pa.uint32()), "neuron": pa.array(n, pa.uint32()),
                "u": pa.array(u, pa.int32()), "v": pa.array(v, pa.int32()),
            }),
            a.record_state,
        )
    import brian2_loihi  # noqa: F401  (for the version line)
    from importlib.metadata import version

    print(f"brian2-loihi {version('brian2-loihi')} (brian2 {version('brian2')}): {len(s_step)} spikes of {a.neurons} neurons in {a.steps} steps -> {a.out}")


if __name__ == "__main__":
    main()
