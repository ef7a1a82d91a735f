#!/usr/bin/env python3
"""NEST 3.10 counterpart of `aniso simulate --backend nest`: the same options, the same Parquet and
TOML files (docs/cli.md), simulated by NEST itself (single-threaded `iaf_psc_alpha`).

    python nest_simulate.py --edges E.parquet --params P.toml [--input I.parquet] --neurons N \
        --t-ms T [--dt-ms 0.1] [--v0 V0.parquet] --out spikes.parquet \
        [--record-vm 0,1,10 --vm-out vm.parquet]
    python nest_simulate.py --nest-version

How the files become a NEST network (docs/crosscheck.md):
- neurons: `iaf_psc_alpha` with the parameter file's values; V_m(0) from `--v0`, E_L for the rest;
- edges: one `static_synapse` per row (NEST 3 array `Connect`, `one_to_one`); duplicate rows are
  multapses; the weight's sign picks the excitatory or the inhibitory alpha channel;
- input: one `spike_generator` per (neuron, weight, delay) group of input rows; rows at the same
  time become one spike with that multiplicity;
- spikes: a `spike_recorder` on every neuron, `time_ms` = NEST's stamp;
- V_m: a `multimeter` with interval dt; NEST delivers the samples up to t − min_delay only.

`simulate(...)` is the same run as a function, for the scripts that regenerate the reference vectors.
"""
import argparse
import os
import sys
import tomllib

os.environ.setdefault("PYNEST_QUIET", "1")

import numpy as np  # noqa: E402
import pyarrow as pa  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402

# (our name, NEST's name, unit-suffixed alias) of every parameter-file key.
PARAM_NAMES = [
    ("C_m", "C_m", "C_m_pF"),
    ("tau_m", "tau_m", "tau_m_ms"),
    ("g_L", None, "g_L_nS"),
    ("E_L", "E_L", "E_L_mV"),
    ("V_th", "V_th", "V_th_mV"),
    ("V_reset", "V_reset", "V_reset_mV"),
    ("t_ref", "t_ref", "t_ref_ms"),
    ("tau_syn_ex", "tau_syn_ex", "tau_syn_ex_ms"),
    ("tau_syn_in", "tau_syn_in", "tau_syn_in_ms"),
    ("I_e", "I_e", "I_e_pA"),
    ("V_min", "V_min", "V_min_mV"),
]


def read_params(path):
    """The parameter file as NEST `iaf_psc_alpha` parameters (same rules as `aniso simulate`)."""
    with open(path, "rb") as f:
        raw = tomllib.load(f)
    aliases = {alias: name for name, _, alias in PARAM_NAMES}
    known = {name for name, _, _ in PARAM_NAMES}
    p = {}
    for key, value in raw.items():
        name = aliases.get(key, key)
        if name not in known:
            sys.exit(f"{path}: unknown parameter `{key}`")
        p[name] = float(value)
    if ("tau_m" in p) == ("g_L" in p):
        sys.exit(f"{path}: give exactly one of `tau_m` (ms) and `g_L` (nS)")
    if "g_L" in p:
        p["tau_m"] = p["C_m"] / p.pop("g_L")
    p.setdefault("I_e", 0.0)
    return {nest_name: p[name] for name, nest_name, _ in PARAM_NAMES if nest_name and name in p}


def read_table(path, columns):
    t = pq.read_table(path)
    missing = [c for c in columns if c not in t.column_names]
    if missing:
        sys.exit(f"{path}: missing column(s) {missing}")
    return {c: t.column(c).to_numpy() for c in columns}


def simulate(n, params, dt, t_ms, edges, inputs=None, v0=None, record=()):
    """Runs NEST once (fresh kernel, 1 thread) and returns (spike_times, spike_neurons,
    vm_times, vm_neurons, vm_values), each sorted by (time, neuron).

    `edges` = (source, target, weight_pA, delay_ms) arrays, `inputs` = (time_ms, neuron, weight_pA,
    delay_ms) arrays or None, `v0` = per-neuron V_m(0) array or None (E_L for all)."""
    import nest

    nest.verbosity = nest.VerbosityLevel.ERROR
    nest.ResetKernel()
    nest.SetKernelStatus({"local_num_threads": 1, "resolution": dt})
    nodes = nest.Create("iaf_psc_alpha", n, params)
    first = nodes[0].global_id
    # NEST keeps V_m where it was when E_L is set; our simulator starts at E_L: set V_m explicitly.
    nodes.V_m = list(np.full(n, params["E_L"]) if v0 is None else np.asarray(v0, dtype=float))

    src, tgt, w, d = edges
    if len(src):
        nest.Connect(
            np.asarray(src, dtype=np.int64) + first,
            np.asarray(tgt, dtype=np.int64) + first,
            conn_spec="one_to_one",
            syn_spec={"synapse_model": "static_synapse", "weight": np.asarray(w, float), "delay": np.asarray(d, float)},
        )

    if inputs is not None and len(inputs[0]):
        times, neuron, weight, delay = (np.asarray(a) for a in inputs)
        groups = {}
        for k in np.lexsort((times, delay, weight, neuron)):
            groups.setdefault((int(neuron[k]), float(weight[k]), float(delay[k])), []).append(float(times[k]))
        keys = list(groups)
        gen_params = []
        for key in keys:
            t, m = np.unique(np.array(groups[key]), return_counts=True)
            gen_params.append({"spike_times": list(t), "spike_multiplicities": [int(x) for x in m]})
        gens = nest.Create("spike_generator", len(keys), params=gen_params)
        nest.Connect(
            gens,
            np.array([k[0] for k in keys], dtype=np.int64) + first,
            conn_spec="one_to_one",
            syn_spec={
                "synapse_model": "static_synapse",
                "weight": np.array([k[1] for k in keys]),
                "delay": np.array([k[2] for k in keys]),
            },
        )

    rec = nest.Create("spike_recorder")
    nest.Connect(nodes, rec)
    mm = None
    if len(record):
        mm = nest.Create("multimeter", params={"record_from": ["V_m"], "interval": dt})
        nest.Connect(mm, nodes[sorted(set(int(i) for i in record))])
    nest.Simulate(t_ms)

    # NEST's times carry float noise (step 249 at dt 0.1 is 24.900000000000002): write them as
    # step · tics_per_step / 1000, NEST's own integer time base and the form `aniso simulate` writes.
    tics_per_step = round(dt * 1000)

    def on_grid(t):
        return np.rint(np.asarray(t, float) / dt).astype(np.int64) * tics_per_step / 1000.0

    ev = rec.get("events")
    s_t, s_n = on_grid(ev["times"]), np.asarray(ev["senders"], np.int64) - first
    order = np.lexsort((s_n, s_t))
    spikes = (s_t[order], s_n[order])
    vm = (np.array([]), np.array([], np.int64), np.array([]))
    if mm is not None:
        ev = mm.get("events")
        v_t, v_n, v = on_grid(ev["times"]), np.asarray(ev["senders"], np.int64) - first, np.asarray(ev["V_m"], float)
        order = np.lexsort((v_n, v_t))
        vm = (v_t[order], v_n[order], v[order])
    return spikes + vm


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--nest-version", action="store_true", help="print NEST's version and exit")
    ap.add_argument("--edges")
    ap.add_argument("--params")
    ap.add_argument("--input")
    ap.add_argument("--neurons", type=int)
    ap.add_argument("--t-ms", type=float)
    ap.add_argument("--dt-ms", type=float, default=0.1)
    ap.add_argument("--v0")
    ap.add_argument("--out")
    ap.add_argument("--record-vm", default="")
    ap.add_argument("--vm-out")
    a = ap.parse_args()
    if a.nest_version:
        import nest

        print(nest.__version__)
        return
    for opt in ("edges", "params", "neurons", "t_ms", "out"):
        if getattr(a, opt) is None:
            ap.error(f"--{opt.replace('_', '-')} is required")
    record = [int(x) for x in a.record_vm.split(",") if x != ""]
    if bool(record) != (a.vm_out is not None):
        ap.error("--record-vm and --vm-out go together")

    params = read_params(a.params)
    e = read_table(a.edges, ["source", "target", "weight_pA", "delay_ms"])
    edges = (e["source"], e["target"], e["weight_pA"], e["delay_ms"])
    inputs = None
    if a.input:
        i = read_table(a.input, ["time_ms", "neuron", "weight_pA", "delay_ms"])
        inputs = (i["time_ms"], i["neuron"], i["weight_pA"], i["delay_ms"])
    v0 = None
    if a.v0:
        t = read_table(a.v0, ["neuron", "v0_mV"])
        v0 = np.full(a.neurons, params["E_L"])
        v0[t["neuron"].astype(np.int64)] = t["v0_mV"]
    s_t, s_n, v_t, v_n, v = simulate(a.neurons, params, a.dt_ms, a.t_ms, edges, inputs, v0, record)

    pq.write_table(pa.table({"time_ms": pa.array(s_t, pa.float64()), "neuron": pa.array(s_n, pa.uint32())}), a.out)
    if a.vm_out:
        pq.write_table(
            pa.table({"time_ms": pa.array(v_t, pa.float64()), "neuron": pa.array(v_n, pa.uint32()), "v_mV": pa.array(v, pa.float64())}),
            a.vm_out,
        )
    print(f"NEST {__import__('nest').__version__}: {len(s_t)} spikes of {a.neurons} neurons in {a.t_ms} ms -> {a.out}")


if __name__ == "__main__":
    main()
