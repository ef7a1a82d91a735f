"""NEST 3.10 side of tools/bench.sh: runs the `aniso simulate --backend nest` input files in NEST.

    python nest_simulate.py DIR --neurons N --t-ms T [--threads K] [--out spikes.parquet]
                            [--compare OURS.parquet]

DIR holds edges.parquet, params.toml, input.parquet and v0.parquet in the documented
`aniso simulate` schema (docs/cli.md). Prints one JSON line: seconds for `import nest`, building
the network (nodes, V_m, connections, generators, recorder), `nest.Simulate`, and the spike count.
With --out, the spikes go to a Parquet file (time_ms, neuron) sorted by time, then neuron; with
--compare, the JSON says whether NEST's spikes equal those of an `aniso simulate` output file
(same neurons at the same steps, time/dt rounded).
"""
import argparse
import json
import os
import sys
import time
import tomllib

t_start = time.perf_counter()
import nest  # noqa: E402  (timed)

t_import = time.perf_counter() - t_start

import numpy as np  # noqa: E402
import pyarrow as pa  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402


def columns(path, names):
    t = pq.read_table(path, columns=names)
    return [t.column(n).to_numpy() for n in names]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--neurons", type=int, required=True)
    ap.add_argument("--t-ms", type=float, required=True)
    ap.add_argument("--dt-ms", type=float, default=0.1)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out")
    ap.add_argument("--compare")
    a = ap.parse_args()
    d = a.dir

    t0 = time.perf_counter()
    if hasattr(nest, "VerbosityLevel"):
        nest.verbosity = nest.VerbosityLevel.ERROR
    else:
        nest.set_verbosity("M_ERROR")
    nest.ResetKernel()
    nest.SetKernelStatus({"local_num_threads": a.threads, "resolution": a.dt_ms})
    with open(os.path.join(d, "params.toml"), "rb") as f:
        params = {k: float(v) for k, v in tomllib.load(f).items()}
    if "g_L" in params:
        params["tau_m"] = params["C_m"] / params.pop("g_L")
    nodes = nest.Create("iaf_psc_alpha", a.neurons, params)
    first = nodes[0].global_id
    v0_path = os.path.join(d, "v0.parquet")
    if os.path.exists(v0_path):
        neuron, v0 = columns(v0_path, ["neuron", "v0_mV"])
        v = np.full(a.neurons, params.get("E_L", -70.0))
        v[neuron] = v0
        nodes.V_m = v.tolist()
    src, tgt, w, delay = columns(
        os.path.join(d, "edges.parquet"), ["source", "target", "weight_pA", "delay_ms"]
    )
    nest.Connect(
        (src.astype(np.int64) + first),
        (tgt.astype(np.int64) + first),
        conn_spec="one_to_one",
        syn_spec={"synapse_model": "static_synapse", "weight": w, "delay": delay},
    )
    input_path = os.path.join(d, "input.parquet")
    n_generators = 0
    if os.path.exists(input_path):
        time_ms, neuron, iw, idelay = columns(
            input_path, ["time_ms", "neuron", "weight_pA", "delay_ms"]
        )
        # One spike_generator per (neuron, weight, delay); repeated times become multiplicities.
        groups = {}
        for t, n, ww, dd in zip(time_ms, neuron, iw, idelay):
            groups.setdefault((int(n), float(ww), float(dd)), []).append(float(t))
        for (n, ww, dd), times in sorted(groups.items()):
            steps, counts = np.unique(np.round(np.array(times) / a.dt_ms).astype(np.int64),
                                      return_counts=True)
            gen = nest.Create("spike_generator", 1, {
                "spike_times": (steps * a.dt_ms).tolist(),
                "spike_multiplicities": counts.tolist(),
            })
            nest.Connect(gen, nodes[n], syn_spec={"weight": ww, "delay": dd})
            n_generators += 1
    rec = nest.Create("spike_recorder")
    nest.Connect(nodes, rec)
    t_build = time.perf_counter() - t0

    t0 = time.perf_counter()
    nest.Simulate(a.t_ms)
    t_sim = time.perf_counter() - t0

    ev = rec.get("events")
    senders = np.asarray(ev["senders"], dtype=np.int64) - first
    times = np.asarray(ev["times"], dtype=np.float64)
    order = np.lexsort((senders, times))
    senders, times = senders[order], times[order]
    if a.out:
        pq.write_table(pa.table({
            "time_ms": pa.array(times, pa.float64()),
            "neuron": pa.array(senders, pa.uint32()),
        }), a.out)
    result = {}
    if a.compare:
        our_t, our_n = columns(a.compare, ["time_ms", "neuron"])
        our_steps = np.round(our_t / a.dt_ms).astype(np.int64)
        o = np.lexsort((our_n, our_steps))
        result["our_spikes"] = int(len(our_n))
        result["identical_spikes"] = bool(
            np.array_equal(our_steps[o], np.round(times / a.dt_ms).astype(np.int64))
            and np.array_equal(our_n[o].astype(np.int64), senders)
        )
    print(json.dumps({
        "nest_version": nest.__version__,
        "threads": a.threads,
        "edges": int(len(src)),
        "generators": n_generators,
        "import_s": t_import,
        "build_s": t_build,
        "simulate_s": t_sim,
        "spikes": int(len(senders)),
        **result,
    }))


if __name__ == "__main__":
    sys.exit(main())
