#!/usr/bin/env bash
# The cost of the drive rules at side 240 (docs/benchmarks.md, "Drive rules"): the anisotropic
# chain (connectivity -> drive, spikes -> stability, trajectories -> read-out) as `aniso run` runs
# it, from an empty cache, under today's rule (weights per draw, repeats collapsed) beside
# `duplicates = "sum"` (every draw a synapse) and `weights = "per_target"`; wall time and peak
# RSS by GNU time, and the stored synapses.
#
#   tools/bench_drive.sh [OUT.csv] [SIDE]     defaults: bench_drive.csv, 240
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-bench_drive.csv}"
side="${2:-240}"
bin="${CARGO_TARGET_DIR:-$root/target}/release/aniso"
[ -x "$bin" ] || (cd "$root" && cargo build --release -q)
[ -x /usr/bin/time ] || { echo "error: needs GNU time at /usr/bin/time (apt-get install time)" >&2; exit 2; }
work="$(mktemp -d /tmp/aniso-bench-drive.XXXXXX)"
mkdir -p "$work/data"
ln -s "$root/data/trajectories" "$work/data/trajectories"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(free -g | awk '/Mem:/{print $2}') GiB; $(date -u '+%F %H:%M') UTC"
echo "side,weights,duplicates,synapses,wall_s,cpu_s,peak_rss_mb" > "$out"
for rule in "per_draw collapse" "per_draw sum" "per_target collapse"; do
  set -- $rule
  weights=$1 duplicates=$2
  sed -e "s/^side = 0 /side = $side /" -e "s/^weights = \"per_draw\"/weights = \"$weights\"/" \
      -e "s/^duplicates = \"collapse\"/duplicates = \"$duplicates\"/" \
      -e "/^\[ensemble\]/,/^\[/ s/^seeds = 5 /seeds = 0 /" -e '/^# Network size and movement length/,$d' \
      "$root/pipeline.toml" > "$work/pipeline.toml"
  rm -rf "$work/data/cache"
  /usr/bin/time -f "%e %U %S %M" -o "$work/time" "$bin" --config "$work/pipeline.toml" -q \
    run "drive[anisotropic]" "stability[anisotropic]" "readout[anisotropic]" > /dev/null
  read -r wall user sys rss < "$work/time"
  syn=$("$bin" --config "$work/pipeline.toml" status --verbose 2>/dev/null \
    | awk '$1 == "connectivity[anisotropic]" {f = 1; next} f && /^[^ ]/ {f = 0} f && /synapses:/ {gsub(",", "", $2); print $2; exit}')
  cpu=$(awk "BEGIN{print $user+$sys}")
  printf 'side %4d %-10s %-8s %12s synapses %8.2f s wall %8.2f s CPU %7d MB\n' \
    "$side" "$weights" "$duplicates" "${syn:-?}" "$wall" "$cpu" "$((rss / 1024))"
  echo "$side,$weights,$duplicates,${syn:-},$wall,$cpu,$((rss / 1024))" >> "$out"
done
rm -rf "$work"
