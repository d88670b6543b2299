#!/usr/bin/env bash
# `make bench`: the side-by-side integration benchmark (montelux vs scipy vs vegas).
# Makes its own virtual environment benches/.venv (vegas, scipy, numpy, matplotlib, maturin;
# the project's .venv is left alone), builds montelux in release mode and installs it there,
# runs the Rust point-generation bench if it builds, then benches/integration.py, which
# writes benches/RESULTS.md, benches/error_vs_time.png and benches/results.json.
# Everything runs on one thread. About 5 minutes on a 2-core machine, 8-9 the first time.
#
#   bash benches/run.sh             # the full run
#   bash benches/run.sh --quick     # smoke test: tiny sizes, writes to /tmp/montelux-bench-quick
#   BENCH_CARGO=0 bash benches/run.sh   # skip `cargo bench`
set -euo pipefail
cd "$(dirname "$0")/.."

. benches/common.sh
export RAYON_NUM_THREADS=1

VENV=benches/.venv
bench_venv "$VENV" "import vegas, scipy, numpy, matplotlib, maturin" vegas "scipy>=1.9" "numpy>=1.21" "matplotlib>=3.5" "maturin>=1.5,<2"

# Our own cargo target folder (inside the gitignored venv): a build of the project running
# at the same time in target/ cannot pull files from under this one. The first run compiles
# from scratch (~1.5 min for the wheel, ~1.5 min for the Rust bench); later runs are incremental.
export CARGO_TARGET_DIR="$PWD/$VENV/cargo-target"

TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

bench_build_wheel

ARGS=("$@")
if [ "${BENCH_CARGO:-1}" != "0" ] && [[ " ${ARGS[*]-} " != *" --quick "* ]]; then
  echo "== cargo bench -p montelux-bench --bench points (Rust-only point rates; 5 min limit) =="
  set +e
  timeout 300 cargo bench -p montelux-bench --bench points -- --warm-up-time 1 --measurement-time 2 \
    >"$TMP/cargo-bench.log" 2>&1
  rc=$?
  set -e
  grep -E "M points/s|^error" "$TMP/cargo-bench.log" || true
  echo "   (exit status $rc)"
  export MONTELUX_CARGO_BENCH_LOG="$TMP/cargo-bench.log" MONTELUX_CARGO_BENCH_RC=$rc
fi

echo "== benches/integration.py =="
if [[ " ${ARGS[*]-} " == *" --quick "* ]]; then
  out="${TMPDIR:-/tmp}/montelux-bench-quick"
  python benches/integration.py --out "$out" "$@"
  echo "quick run: see $out/RESULTS.md (benches/RESULTS.md is only written by the full run)"
else
  python benches/integration.py "$@"
fi
