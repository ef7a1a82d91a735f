#!/usr/bin/env bash
# Creates (or reuses) the Python virtual environments the tests and benchmarks need, and prints the
# path of each environment's python on stdout, one line per name. Reuse: an existing environment that
# already imports its packages is kept as it is; otherwise it is (re)created.
#
#   tools/venv.sh pyarrow   .venv               pyarrow, polars, duckdb (interoperability tests)
#   tools/venv.sh nest      .venv-nest          NEST 3.10 (nest-simulator), numpy, pyarrow
#   tools/venv.sh loihi     .venv-brian2loihi   brian2-loihi 0.5.2 on brian2 2.9.0 and numpy < 2, pyarrow
#   tools/venv.sh stats     .venv-stats         scipy, statsmodels, numpy, pyarrow
#   tools/venv.sh lava      .venv-lava          lava-nc 0.10.0 (needs Python 3.10: python3.10 on PATH or
#                                               under ~/.pyenv/versions/; only for regenerating vectors)
#   tools/venv.sh pyarrow nest loihi stats      several at once (the README's test command)
#
# ANISO_VENV_DIR overrides where the environments live (default: the repository root).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
dir="${ANISO_VENV_DIR:-$root}"
[ $# -ge 1 ] || { echo "usage: tools/venv.sh pyarrow|nest|loihi|stats|lava ..." >&2; exit 2; }

python310() {
  # A pyenv shim named python3.10 may be on PATH without working: try each candidate.
  local p
  for p in "$(command -v python3.10 2>/dev/null)" $(ls -d "$HOME"/.pyenv/versions/3.10.*/bin/python 2>/dev/null | sort -rV); do
    if [ -n "$p" ] && "$p" -c 'import sys; assert sys.version_info[:2] == (3, 10)' >/dev/null 2>&1; then
      echo "$p"; return
    fi
  done
  echo "tools/venv.sh: lava-nc 0.10 needs Python 3.10 (python3.10 on PATH or ~/.pyenv/versions/3.10.*)" >&2
  exit 1
}

one() {
  local name="$1" venv imports base=python3
  local -a pkgs
  case "$name" in
    pyarrow) venv="$dir/.venv";             imports="import pyarrow, polars, duckdb";              pkgs=(pyarrow polars duckdb) ;;
    nest)    venv="$dir/.venv-nest";        imports="import nest, numpy, pyarrow";                 pkgs=("nest-simulator==3.10.*" numpy pyarrow) ;;
    # pyarrow 22 and later need numpy 2; brian2 2.9 needs numpy < 2.
    loihi)   venv="$dir/.venv-brian2loihi"; imports="import brian2, brian2_loihi, numpy, pyarrow"; pkgs=("numpy<2" "brian2==2.9.0" "brian2-loihi==0.5.2" "pyarrow<22") ;;
    stats)   venv="$dir/.venv-stats";       imports="import scipy, statsmodels, numpy, pyarrow";   pkgs=(numpy scipy statsmodels pyarrow) ;;
    lava)    venv="$dir/.venv-lava";        imports="import lava.proc.lif.process, scipy, numpy";  pkgs=("lava-nc==0.10.0") ;;
    *) echo "tools/venv.sh: unknown environment '$name' (expected pyarrow, nest, loihi, stats or lava)" >&2; exit 2 ;;
  esac
  local py="$venv/bin/python"
  # NEST prints a banner on import; keep stdout for the path only.
  if [ -x "$py" ] && PYNEST_QUIET=1 "$py" -c "$imports" >/dev/null 2>&1; then
    echo "$py"; return
  fi
  [ "$name" = lava ] && base=$(python310)
  echo "tools/venv.sh: creating $venv (${pkgs[*]})" >&2
  rm -rf "$venv"
  "$base" -m venv "$venv" >&2
  "$venv/bin/pip" install -q --disable-pip-version-check "${pkgs[@]}" >&2
  if ! PYNEST_QUIET=1 "$py" -c "$imports" >/dev/null 2>&1; then
    echo "tools/venv.sh: $venv was installed but '$imports' fails" >&2
    "$py" -c "$imports" >&2 || true
    exit 1
  fi
  echo "$py"
}

for name in "$@"; do one "$name"; done
