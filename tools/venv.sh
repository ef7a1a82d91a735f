#!/usr/bin/env bash
# Creates (or reuses) the Python virtual environments the tests and benchmarks need, and prints the
# path of the environment's python on stdout. Reuse: an existing environment that already imports its
# packages is kept as it is; otherwise it is (re)created.
#
#   tools/venv.sh pyarrow   .venv               pyarrow, polars, duckdb (interoperability tests)
#   tools/venv.sh nest      .venv-nest          NEST 3.10 (nest-simulator), numpy, pyarrow
#   tools/venv.sh loihi     .venv-brian2loihi   brian2-loihi 0.5.2 on brian2 2.9.0 and numpy < 2, pyarrow
#   tools/venv.sh stats     .venv-stats         scipy, statsmodels, numpy, pyarrow
#
# ANISO_VENV_DIR overrides where the environments live (default: the repository root).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
dir="${ANISO_VENV_DIR:-$root}"
name="${1:?usage: tools/venv.sh pyarrow|nest|loihi|stats}"
case "$name" in
  pyarrow) venv="$dir/.venv";             imports="import pyarrow, polars, duckdb";                 pkgs=(pyarrow polars duckdb) ;;
  nest)    venv="$dir/.venv-nest";        imports="import nest, numpy, pyarrow";                    pkgs=("nest-simulator==3.10.*" numpy pyarrow) ;;
  loihi)   venv="$dir/.venv-brian2loihi"; imports="import brian2, brian2_loihi, numpy, pyarrow";    pkgs=("numpy<2" "brian2==2.9.0" "brian2-loihi==0.5.2" "pyarrow<22") ;;
  stats)   venv="$dir/.venv-stats";       imports="import scipy, statsmodels, numpy, pyarrow";      pkgs=(numpy scipy statsmodels pyarrow) ;;
  *) echo "tools/venv.sh: unknown environment '$name' (expected pyarrow, nest, loihi or stats)" >&2; exit 2 ;;
esac
py="$venv/bin/python"
# NEST prints a banner on import; keep stdout for the path only.
if [ -x "$py" ] && "$py" -c "$imports" >/dev/null 2>&1; then
  echo "$py"; exit 0
fi
echo "tools/venv.sh: creating $venv (${pkgs[*]})" >&2
rm -rf "$venv"
python3 -m venv "$venv" >&2
"$venv/bin/pip" install -q --disable-pip-version-check "${pkgs[@]}" >&2
if ! "$py" -c "$imports" >/dev/null 2>&1; then
  echo "tools/venv.sh: $venv was installed but '$imports' fails" >&2
  "$py" -c "$imports" >&2 || true
  exit 1
fi
echo "$py"
