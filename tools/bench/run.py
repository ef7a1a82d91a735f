"""Runs our benchmarks and, where installed, the reference software on the same input side by side,
and prints one Markdown table with the ratios (called by tools/bench.sh; standard library only).

Peers: NEST 3.10 (tools/bench/nest_simulate.py), brian2-loihi 0.5.2
(tools/bench/brian2_loihi_simulate.py), statsmodels (tools/bench_elastic_net_statsmodels.py), each
in its tools/venv.sh environment. A peer whose environment is missing is reported as skipped
(tools/bench.sh --install-peers creates the environments).
"""
import argparse
import json
import os
import platform
import re
import resource
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
VENVS = {"nest": ".venv-nest", "loihi": ".venv-brian2loihi", "stats": ".venv-stats"}
VENV_IMPORTS = {
    "nest": "import nest, numpy, pyarrow",
    "loihi": "import brian2, brian2_loihi, numpy, pyarrow",
    "stats": "import scipy, statsmodels, numpy, pyarrow",
}


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def children_cpu_s():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(cmd, **kw):
    """Runs cmd; returns (stdout, wall seconds, CPU seconds of the child)."""
    cpu0, t0 = children_cpu_s(), time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    wall, cpu = time.perf_counter() - t0, children_cpu_s() - cpu0
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stderr[-2000:]}")
    return p.stdout, wall, cpu


def timed(cmd, reps):
    """Median and minimum wall time and median CPU time of `reps` runs (after one warm-up run that
    brings the files into the page cache)."""
    run(cmd)
    walls, cpus = [], []
    for _ in range(reps):
        _, w, c = run(cmd)
        walls.append(w)
        cpus.append(c)
    return {"median_s": statistics.median(walls), "min_s": min(walls),
            "cpu_median_s": statistics.median(cpus), "reps": reps}


def peer_python(name, install):
    """The environment's python if it imports its packages (created first with --install-peers)."""
    if install:
        p = subprocess.run([os.path.join(ROOT, "tools", "venv.sh"), name],
                           capture_output=True, text=True)
        return p.stdout.strip() if p.returncode == 0 else None
    py = os.path.join(os.environ.get("ANISO_VENV_DIR", ROOT), VENVS[name], "bin", "python")
    if os.path.exists(py) and subprocess.run([py, "-c", VENV_IMPORTS[name]],
                                             capture_output=True).returncode == 0:
        return py
    return None


def peer_json(stdout):
    return json.loads(stdout.strip().splitlines()[-1])


def ms(s):
    return f"{s * 1e3:.1f} ms"


def sec(s):
    return f"{s:.2f} s" if s >= 0.995 else f"{s * 1e3:.0f} ms"


def ratio(peer, ours):
    return f"{peer / ours:.1f}×" if peer and ours else "–"


class Bench:
    def __init__(self, a):
        self.a = a
        self.missing = "skipped (--no-peers)" if a.no_peers else "{} not installed"
        self.rows = []  # (what, ours, peer, ratio, note)
        self.raw = {}
        self.aniso = a.aniso
        self.ex = a.examples

    def row(self, what, ours, peer="–", r="–", note=""):
        self.rows.append((what, ours, peer, r, note))

    # ---- aniso simulate on the NEST benchmark network, NEST 3.10 on the same files
    def nest(self):
        d, run_cfg = os.path.join(self.a.work, "nest"), self.run_cfg
        out = os.path.join(self.a.work, "nest_spikes.parquet")
        base = [self.aniso, "simulate", "--backend", "nest", "--edges", f"{d}/edges.parquet",
                "--params", f"{d}/params.toml", "--input", f"{d}/input.parquet",
                "--v0", f"{d}/v0.parquet", "--neurons", str(run_cfg["neurons"])]
        full = timed(base + ["--t-ms", str(run_cfg["t_ms"]), "--out", out], self.a.reps)
        start = timed(base + ["--t-ms", "0.1", "--out", out + ".startup"], self.a.reps)
        stdout, _, _ = run(base + ["--t-ms", str(run_cfg["t_ms"]), "--out", out])
        spikes = int(stdout.split()[0])
        self.raw["aniso_nest"] = {"whole_process": full, "startup_t_0.1ms": start,
                                  "spikes": spikes}
        phases = self.phases(base + ["--t-ms", str(run_cfg["t_ms"]), "--out", out])
        self.raw["aniso_nest"]["phases_ms"] = phases
        py = peer_python("nest", self.a.install_peers)
        peer = {}
        if py and not self.a.no_peers:
            for threads in (1, 2):
                runs = []
                for _ in range(self.a.peer_reps):
                    o, _, _ = run([py, os.path.join(ROOT, "tools", "bench", "nest_simulate.py"), d,
                                   "--neurons", str(run_cfg["neurons"]),
                                   "--t-ms", str(run_cfg["t_ms"]), "--threads", str(threads),
                                   "--compare", out])
                    runs.append(peer_json(o))
                peer[threads] = {k: statistics.median(r[k] for r in runs)
                                 for k in ("import_s", "build_s", "simulate_s")}
                peer[threads].update({k: runs[0][k] for k in
                                      ("nest_version", "spikes", "identical_spikes")})
            self.raw["nest_peer"] = peer
        what = (f"`aniso simulate --backend nest`, whole process: {run_cfg['neurons']} neurons, "
                f"{run_cfg['edges']:,} synapses, {run_cfg['t_ms']} ms at dt 0.1 ms")
        if peer:
            p1, p2 = peer[1], peer[2]
            same = "identical" if p1["identical_spikes"] else "DIFFERENT"
            self.row(what + " — vs NEST simulate phase, 1 thread", sec(full["median_s"]),
                     sec(p1["simulate_s"]), ratio(p1["simulate_s"], full["median_s"]),
                     f"{spikes:,} spikes, {same} to NEST {p1['nest_version']}")
            self.row("… vs NEST whole run (import + build + simulate), 1 thread", "",
                     sec(p1["import_s"] + p1["build_s"] + p1["simulate_s"]),
                     ratio(p1["import_s"] + p1["build_s"] + p1["simulate_s"], full["median_s"]))
            self.row("… vs NEST simulate phase, 2 threads", "", sec(p2["simulate_s"]),
                     ratio(p2["simulate_s"], full["median_s"]))
            self.row("startup: the same command with `--t-ms 0.1` — vs NEST import + build",
                     ms(start["median_s"]), sec(p1["import_s"] + p1["build_s"]),
                     ratio(p1["import_s"] + p1["build_s"], start["median_s"]))
        else:
            self.row(what, sec(full["median_s"]), self.missing.format("NEST"), "–",
                     f"{spikes:,} spikes")
            self.row("startup: the same command with `--t-ms 0.1`", ms(start["median_s"]))

    def phases(self, cmd):
        """Median of each `--timings` phase over the repetitions."""
        acc = {}
        for _ in range(self.a.reps):
            p = subprocess.run(cmd + ["--timings"], capture_output=True, text=True)
            for m in re.finditer(r"timing (.*): ([0-9.]+) ms", p.stderr):
                acc.setdefault(m[1], []).append(float(m[2]))
        return {k: statistics.median(v) for k, v in acc.items()}

    # ---- aniso simulate on the Loihi benchmark network, brian2-loihi on the same files
    def loihi(self):
        d, run_cfg = os.path.join(self.a.work, "loihi"), self.run_cfg
        steps = run_cfg["steps"]
        out = os.path.join(self.a.work, "loihi_spikes.parquet")
        base = [self.aniso, "simulate", "--backend", "loihi", "--edges", f"{d}/edges.parquet",
                "--params", f"{d}/params.toml", "--neurons", str(run_cfg["neurons"])]
        one = timed(base + ["--input", f"{d}/input_1step.parquet", "--steps", "1",
                            "--out", out + ".1step"], self.a.reps)
        full = timed(base + ["--input", f"{d}/input.parquet", "--steps", str(steps),
                             "--out", out], self.a.reps)
        stdout, _, _ = run(base + ["--input", f"{d}/input.parquet", "--steps", str(steps),
                                   "--out", out])
        spikes = int(stdout.split()[0])
        per_step = (full["median_s"] - one["median_s"]) / (steps - 1)
        self.raw["aniso_loihi"] = {"one_step": one, "full": full, "steps": steps,
                                   "spikes": spikes, "per_step_s": per_step,
                                   "phases_ms": self.phases(base + [
                                       "--input", f"{d}/input_1step.parquet", "--steps", "1",
                                       "--out", out + ".1step"])}
        py = peer_python("loihi", self.a.install_peers)
        peer = None
        if py and not self.a.no_peers:
            k = self.a.b2l_steps
            o, _, _ = run([py, os.path.join(ROOT, "tools", "bench", "brian2_loihi_simulate.py"), d,
                           "--neurons", str(run_cfg["neurons"]), "--steps", str(k),
                           "--compare", out])
            peer = peer_json(o)
            self.raw["brian2_loihi_peer"] = peer
        what = (f"`aniso simulate --backend loihi`: {run_cfg['neurons']} neurons, "
                f"{run_cfg['edges']:,} synapses, {spikes / steps:.0f} spikes per step")
        if peer:
            k = peer["steps"]
            same = "identical" if peer["identical_spikes"] else "DIFFERENT"
            self.row(what + " — per step (from the 1-step and the "
                     f"{steps}-step run) vs brian2-loihi per step ({k} steps)",
                     f"{per_step * 1e3:.3f} ms", f"{peer['run_s'] / k * 1e3:.1f} ms",
                     ratio(peer["run_s"] / k, per_step),
                     f"spikes of the first {k} steps {same} to brian2-loihi 0.5.2")
            self.row("… 1-step run, whole process — vs brian2-loihi import + build",
                     ms(one["median_s"]), sec(peer["import_s"] + peer["build_s"]),
                     ratio(peer["import_s"] + peer["build_s"], one["median_s"]))
            total = peer["import_s"] + peer["build_s"] + peer["run_s"] / k * steps
            self.row(f"… {steps}-step run, whole process — vs brian2-loihi whole run "
                     f"({steps} steps extrapolated from {k})", sec(full["median_s"]), sec(total),
                     ratio(total, full["median_s"]))
        else:
            self.row(what + " — per step", f"{per_step * 1e3:.3f} ms",
                     self.missing.format("brian2-loihi"))
            self.row("… 1-step run, whole process", ms(one["median_s"]))
            self.row(f"… {steps}-step run, whole process", sec(full["median_s"]))

    # ---- our simulation phase alone, and the 25-trial protocol (no peer runs these)
    def engines(self):
        o, _, _ = run([os.path.join(self.ex, "bench_nest"), "--reps", str(max(3, self.a.reps // 2))])
        self.raw["bench_nest"] = o
        for m in re.finditer(r"(\d) thread\(s\): (\d+) spikes .*?median ([0-9.]+) ms", o):
            self.row(f"NEST simulation phase alone (`bench_nest`, I_e only), {m[1]} thread(s)",
                     f"{float(m[3]):.0f} ms", "", "", f"{int(m[2]):,} spikes")
        o, _, _ = run([os.path.join(self.ex, "bench_paper_protocol"), "3"], cwd=ROOT)
        self.raw["bench_paper_protocol"] = o
        for m in re.finditer(r"(\w+)\s+(\d) thread\(s\): median ([0-9.]+) s .*? for (\d+) steps: "
                             r"(\d+) steps/s, ([0-9.e+]+) synaptic", o):
            self.row(f"Loihi 25-trial protocol with pool, seed-2 `{m[1]}` network "
                     f"({m[4]} steps), {m[2]} thread(s) — vs the chip: 25 trials × 1.49 s "
                     "(paper, pool read-out only)", f"{float(m[3]):.3f} s", "37.25 s",
                     ratio(37.25, float(m[3])), f"{float(m[6]):.2e} synaptic events/s")

    # ---- the elastic net: our example and statsmodels on the same data (one place to adapt)
    def elastic_net(self):
        d = os.path.join(self.a.work, "enet")
        o, _, _ = run([os.path.join(self.ex, "bench_elastic_net"), "--out", d])
        self.raw["bench_elastic_net"] = o
        m = re.search(r"50 sweeps: best ([0-9.]+) s, median ([0-9.]+) s", o)
        ours = float(m[2]) if m else None
        py = peer_python("stats", self.a.install_peers)
        peer_s, note = None, ""
        if py and not self.a.no_peers:
            sweeps = "50" if self.a.enet_full else "2"
            p, _, _ = run([py, os.path.join(ROOT, "tools", "bench_elastic_net_statsmodels.py"), d,
                           sweeps])
            self.raw["statsmodels"] = p
            full = re.search(r"statsmodels 50 sweeps on .*?: ([0-9.]+) s; max rel diff vs Rust "
                             r"([0-9.e+-]+)", p)
            extra = re.search(r"extrapolated 50 sweeps \((\d+) updates\): ([0-9.]+) s", p)
            check = re.search(r"max rel diff vs Rust ([0-9.e+-]+)", p)
            if full:
                peer_s, note = float(full[1]), f"50 sweeps run; max rel. diff {full[2]}"
            elif extra:
                peer_s = float(extra[2])
                note = (f"statsmodels timed on 2 sweeps, extrapolated to the {extra[1]} coordinate "
                        f"updates of 50 (its cost per update is constant); 2-sweep iterates' max "
                        f"rel. diff {check[1] if check else '?'}")
        what = "elastic net, 4800 × 3601, 50 sweeps (`bench_elastic_net`) — vs statsmodels 0.15"
        if ours is None:
            self.row(what, "output not understood", "", "", "see bench.json")
        elif peer_s:
            self.row(what, sec(ours), sec(peer_s), ratio(peer_s, ours), note)
        else:
            self.row(what, sec(ours), self.missing.format("statsmodels"))

    def machine(self):
        model = platform.processor()
        try:
            for line in open("/proc/cpuinfo"):
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
            mem = [line for line in open("/proc/meminfo") if line.startswith("MemTotal")][0]
            mem_gib = int(mem.split()[1]) / 2**20
        except OSError:
            mem_gib = float("nan")
        rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout
        return (f"{model}, {os.cpu_count()} cores, {mem_gib:.0f} GiB, {rustc.strip()}, "
                f"{platform.system()} {platform.release()}")

    def main(self):
        with open(os.path.join(self.a.work, "run.toml")) as f:
            self.run_cfg = {k.strip(): int(v) for k, v in (line.split("=") for line in f if "=" in line)}
        load0 = os.getloadavg()[0]
        started = time.strftime("%Y-%m-%d %H:%M")
        for name in self.a.only or ["nest", "loihi", "engines", "elastic_net"]:
            log(f"bench: {name}")
            getattr(self, name)()
        load1 = os.getloadavg()[0]
        lines = [
            f"Machine: {self.machine()}.",
            f"Date: {started}; load average {load0:.1f} before, {load1:.1f} after "
            f"(tools/bench.sh; ours: median of {self.a.reps} runs after a warm-up, all cores).",
            "",
            "| what | ours | peer | peer / ours | note |",
            "|---|---|---|---|---|",
        ]
        lines += [f"| {' | '.join(r)} |" for r in self.rows]
        phases = {k: self.raw[k]["phases_ms"] for k in ("aniso_nest", "aniso_loihi")
                  if k in self.raw}
        if phases:
            lines += ["", "`aniso simulate --timings`, median ms per phase "
                      "(NEST: the 500 ms run; Loihi: the 1-step run):", "",
                      "| phase | " + " | ".join(phases) + " |",
                      "|---|" + "---|" * len(phases)]
            names = list(dict.fromkeys(n for p in phases.values() for n in p))
            for n in names:
                lines.append(f"| {n} | " + " | ".join(
                    f"{p[n]:.1f}" if n in p else "–" for p in phases.values()) + " |")
        text = "\n".join(lines) + "\n"
        print(text)
        with open(os.path.join(self.a.work, "bench.md"), "w") as f:
            f.write(text)
        with open(os.path.join(self.a.work, "bench.json"), "w") as f:
            json.dump({"machine": self.machine(), "date": started, "load": [load0, load1],
                       "raw": self.raw}, f, indent=1, default=str)
        log(f"bench: table and raw figures (bench.md, bench.json) in {self.a.work}")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--aniso", required=True)
    ap.add_argument("--examples", required=True, help="directory of the built examples")
    ap.add_argument("--work", required=True, help="holds the bench_network files; outputs go here")
    ap.add_argument("--reps", type=int, default=11)
    ap.add_argument("--peer-reps", type=int, default=3)
    ap.add_argument("--b2l-steps", type=int, default=100)
    ap.add_argument("--no-peers", action="store_true")
    ap.add_argument("--install-peers", action="store_true")
    ap.add_argument("--enet-full", action="store_true",
                    help="statsmodels runs all 50 sweeps (about 12 minutes) instead of 2")
    ap.add_argument("--only", nargs="*", choices=["nest", "loihi", "engines", "elastic_net"])
    Bench(ap.parse_args()).main()


if __name__ == "__main__":
    main()
