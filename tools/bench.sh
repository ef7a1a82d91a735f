#!/usr/bin/env bash
# One benchmark command: builds the release binary and the benchmark examples, writes the benchmark
# networks as `aniso simulate` input files, times our side and — where their environments exist —
# NEST 3.10, brian2-loihi 0.5.2 and statsmodels on the same input, and prints one Markdown table
# with the ratios (docs/benchmarks.md comes from it).
#
#   tools/bench.sh [--work DIR] [--install-peers] [--no-peers] [--reps N] [--peer-reps N]
#                  [--b2l-steps K] [--enet-full] [--only nest loihi engines elastic_net]
#
# Peers run from the tools/venv.sh environments (ANISO_VENV_DIR as there); --install-peers creates
# missing ones (about 1.6 GB, a few minutes). Run it on a quiet machine: every figure is wall time.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="${TMPDIR:-/tmp}/aniso-bench"
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --work) work="$2"; shift 2 ;;
    *) args+=("$1"); shift ;;
  esac
done
target="${CARGO_TARGET_DIR:-$root/target}"
cd "$root"
cargo build --release --quiet --bin aniso --example bench_network --example bench_nest \
  --example bench_paper_protocol --example bench_elastic_net
mkdir -p "$work"
"$target/release/examples/bench_network" --out "$work" >&2
exec python3 "$root/tools/bench/run.py" --aniso "$target/release/aniso" \
  --examples "$target/release/examples" --work "$work" "${args[@]+"${args[@]}"}"
