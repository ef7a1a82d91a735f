#!/usr/bin/env bash
# Sweep benchmarks (docs/benchmarks.md, "Sweeps"): chains per minute of a local sweep, and the
# overhead Slurm adds per array task on the one-node cluster of tools/slurm-local.sh.
#
#   tools/bench_sweep.sh [SWEEP] [SHARDS]      defaults: anisotropy 8
#
# 1. `aniso sweep SWEEP` from an empty cache in a scratch copy of the repository's config: wall
#    time, stages computed, and chains (one per computed read-out or, without read-outs, per
#    computed stability stage) per minute.
# 2. With everything cached: SHARDS runs of `aniso sweep SWEEP --shard I/SHARDS` one after
#    another (what each array task does), then the same as a Slurm array (submit to last task
#    done). Overhead per task = (array wall - sequential wall) / SHARDS; the array runs at most
#    `nproc` tasks at once, so on 2 cores this is an upper bound.
set -euo pipefail
calc() { awk "BEGIN { printf \"%.6f\", $1 }"; }
root="$(cd "$(dirname "$0")/.." && pwd)"
sweep="${1:-anisotropy}"
shards="${2:-8}"
bin="${CARGO_TARGET_DIR:-$root/target}/release/aniso"
[ -x "$bin" ] || (cd "$root" && cargo build --release -q)
work="$(mktemp -d /tmp/aniso-bench-sweep.XXXXXX)"
mkdir -p "$work/data"
ln -s "$root/data/trajectories" "$work/data/trajectories"
cp "$root/pipeline.toml" "$work/pipeline.toml"
cfg="$work/pipeline.toml"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $(date -u +%F)"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"

t0=$(date +%s.%N)
"$bin" --config "$cfg" sweep "$sweep" > "$work/local.log"
t1=$(date +%s.%N)
wall=$(calc "$t1 - $t0")
stages=$(grep -c " computed in " "$work/local.log" || true)
chains=$(grep " computed in " "$work/local.log" | grep -c "^readout\[" || true)
[ "$chains" -gt 0 ] || chains=$(grep " computed in " "$work/local.log" | grep -c "^stability\[" || true)
printf 'local sweep %s: %.1f s wall, %d stages computed, %d chains, %.1f chains/min\n' \
  "$sweep" "$wall" "$stages" "$chains" "$(calc "$chains * 60 / $wall")"

t0=$(date +%s.%N)
for i in $(seq 0 $((shards - 1))); do
  "$bin" --config "$cfg" --quiet --jobs 1 sweep "$sweep" --shard "$i/$shards"
done
t1=$(date +%s.%N)
seq_wall=$(calc "$t1 - $t0")
printf 'cached shards, one after another: %.2f s for %d shards (%.2f s each)\n' \
  "$seq_wall" "$shards" "$(calc "$seq_wall / $shards")"

if command -v sbatch >/dev/null && sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix)'; then
  "$bin" --config "$cfg" --quiet --jobs 1 sweep "$sweep" --slurm --shards "$shards" --cpus-per-task 1
  t0=$(date +%s.%N)
  job=$(sbatch --parsable "$work/sweep_$sweep.sbatch" | cut -d';' -f1)
  while [ -n "$(squeue -h -j "$job" 2>/dev/null)" ]; do sleep 0.2; done
  t1=$(date +%s.%N)
  arr_wall=$(calc "$t1 - $t0")
  printf 'the same as a Slurm array: %.2f s submit to done; overhead %.2f s per task\n' \
    "$arr_wall" "$(calc "($arr_wall - $seq_wall) / $shards")"
else
  echo "no Slurm cluster (tools/slurm-local.sh start): array overhead not measured"
fi
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
rm -rf "$work"
