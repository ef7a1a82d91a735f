#!/usr/bin/env python3
"""Recomputes the expected outputs of tests/vectors/nest/* (spikes.csv, vm.csv) with NEST from each
folder's inputs (params.json, edges.csv, input.csv, v0.csv) and compares them with the committed files,
byte for byte. `--write` overwrites the files instead.

    $(tools/venv.sh nest) tools/crosscheck/regen_nest_vectors.py [--write] [FOLDER ...]
"""
import json
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import regen  # noqa: E402
from nest_simulate import simulate  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2] / "tests" / "vectors" / "nest"




def outputs(folder):
    p = json.loads((folder / "params.json").read_text())
    params = {
        "C_m": p["C_m_pF"], "tau_m": p["tau_m_ms"], "tau_syn_ex": p["tau_syn_ex_ms"], "tau_syn_in": p["tau_syn_in_ms"],
        "E_L": p["E_L_mV"], "V_th": p["V_th_mV"], "V_reset": p["V_reset_mV"], "t_ref": p["t_ref_ms"], "I_e": p["I_e_pA"],
    }
    if p["V_min_mV"] is not None:
        params["V_min"] = p["V_min_mV"]
    e = regen.columns(folder / "edges.csv", float)
    i = regen.columns(folder / "input.csv", float)
    v = regen.columns(folder / "v0.csv", float)
    v0 = np.full(p["n_neurons"], params["E_L"])
    v0[v["neuron"].astype(int)] = v["v0_mV"]
    s_t, s_n, v_t, v_n, vm = simulate(
        p["n_neurons"], params, p["dt_ms"], p["sim_time_ms"],
        (e["pre"].astype(int), e["post"].astype(int), e["weight_pA"], e["delay_ms"]),
        (i["time_ms"], i["neuron"].astype(int), i["weight_pA"], i["delay_ms"]),
        v0, p["vm_neurons"],
    )
    spikes = "time_ms,neuron\n" + "".join(f"{t!r},{n}\n" for t, n in zip(s_t.tolist(), s_n.tolist()))
    trace = "time_ms,neuron,v_mV\n" + "".join(
        f"{t!r},{n},{x!r}\n" for t, n, x in zip(v_t.tolist(), v_n.tolist(), vm.tolist())
    )
    return {"spikes.csv": spikes, "vm.csv": trace}


if __name__ == "__main__":
    regen.main(__doc__, sorted(d for d in ROOT.iterdir() if d.is_dir()), outputs)
