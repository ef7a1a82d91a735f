#!/usr/bin/env bash
# How cost grows with the network (docs/benchmarks.md, "Network size"): one chain
# (connectivity -> spikes -> stability, trajectories -> read-out) per network, for both size rules
# at E sides 30, 60, 120, 240 (and 480 under fixed_in_degree), each stage in its own process so
# that its wall time, CPU time and peak RSS are its own; then the whole chain as `aniso run` runs
# it (stability and read-out side by side) for its wall time and peak RSS.
#
#   tools/bench_size.sh [OUT.csv] [SIDES...]     defaults: bench_size.csv, all sides
#
# Prints one line per (rule, side, network, stage) and writes them as CSV:
#   rule,side,network,neurons,synapses,stage,wall_s,cpu_s,peak_rss_mb
# where stage `chain` is the whole chain. Needs GNU time (/usr/bin/time).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-bench_size.csv}"
shift || true
sides=("$@")
bin="${CARGO_TARGET_DIR:-$root/target}/release/aniso"
[ -x "$bin" ] || (cd "$root" && cargo build --release -q)
[ -x /usr/bin/time ] || { echo "error: needs GNU time at /usr/bin/time (apt-get install time)" >&2; exit 2; }
work="$(mktemp -d /tmp/aniso-bench-size.XXXXXX)"
mkdir -p "$work/data"
ln -s "$root/data/trajectories" "$work/data/trajectories"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(free -g | awk '/Mem:/{print $2}') GiB; $(date -u '+%F %H:%M') UTC"
echo "rule,side,network,neurons,synapses,stage,wall_s,cpu_s,peak_rss_mb" > "$out"

run() { # label, args...: one process, its wall, CPU and peak RSS
  local label="$1"; shift
  /usr/bin/time -f "%e %U %S %M" -o "$work/time" "$bin" --config "$work/pipeline.toml" -q "$@" > /dev/null
  read -r wall user sys rss < "$work/time"
  echo "$label $wall $(awk "BEGIN{print $user+$sys}") $((rss / 1024))"
}

for rule in full_model fixed_in_degree; do
  if [ ${#sides[@]} -gt 0 ]; then list=("${sides[@]}"); elif [ "$rule" = full_model ]; then list=(30 60 120 240); else list=(30 60 120 240 480); fi
  for side in "${list[@]}"; do
    perlin=cells_per_side
    [ "$rule" = fixed_in_degree ] && perlin=cell_size
    sed -e "s/^side = 0 /side = $side /" -e "s/^rule = \"full_model\"/rule = \"$rule\"/" \
        -e "s/^perlin = \"cells_per_side\"/perlin = \"$perlin\"/" -e "/^\[ensemble\]/,/^\[/ s/^seeds = 5 /seeds = 0 /" \
        -e '/^# Network size and movement length/,$d' \
        "$root/pipeline.toml" > "$work/pipeline.toml"
    for net in anisotropic random; do
      rm -rf "$work/data/cache"
      rows=()
      for stage in "connectivity[$net]" "spikes[$net]" "stability[$net]" trajectories "readout[$net]"; do
        rows+=("$(run "$stage" run "$stage")")
      done
      syn=$("$bin" --config "$work/pipeline.toml" status --verbose 2>/dev/null \
        | awk -v want="connectivity[$net]" '$1 == want {f = 1; next} f && /^[^ ]/ {f = 0} f && /synapses:/ {gsub(",", "", $2); print $2; exit}')
      neurons=$(( side * side + (side / 2) * (side / 2) ))
      rm -rf "$work/data/cache"
      rows+=("$(run chain run "stability[$net]" "readout[$net]")")
      for r in "${rows[@]}"; do
        set -- $r
        printf '%-16s side %4d %-12s %7d neurons %11s synapses  %-24s %8.2f s wall %8.2f s CPU %7d MB\n' \
          "$rule" "$side" "$net" "$neurons" "${syn:-?}" "$1" "$2" "$3" "$4"
        echo "$rule,$side,$net,$neurons,${syn:-},$1,$2,$3,$4" >> "$out"
      done
    done
  done
done
rm -rf "$work"
echo "wrote $out"
