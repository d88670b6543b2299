#!/usr/bin/env bash
# The ray-tracing benchmark: montelux's BVH vs Embree 4 (PyPI `embreex`), side by side.
# Makes its own virtual environment benches/.venv-rt (numpy, embreex, maturin; the project's
# .venv and benches/.venv are left alone), builds montelux in release mode from the repo root
# and installs the wheel there, runs the Rust-only `cargo bench -p montelux-bench --bench bvh` if it
# finishes within its time limit, then benches/raytracing.py, which writes
# benches/RESULTS-raytracing.md. About 4-6 minutes on a 2-core machine (more when cargo has
# to compile montelux from scratch; before each of its two timed worker processes the Python
# part waits up to 60 s, `--max-wait`, for other jobs to leave the CPUs idle).
#
#   bash benches/raytracing.sh               # the full run
#   bash benches/raytracing.sh --quick       # smoke test: small sizes, writes to /tmp/montelux-rt-quick
#   BENCH_CARGO=0 bash benches/raytracing.sh # skip `cargo bench`
set -euo pipefail
cd "$(dirname "$0")/.."

. benches/common.sh
unset RAYON_NUM_THREADS   # raytracing.py sets it per worker process

bench_venv benches/.venv-rt "import numpy, embreex, maturin" "numpy>=1.21" "embreex==4.4.0.post1" "maturin>=1.5,<2"

TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

bench_build_wheel
python -c "import embreex; print('embreex', embreex.__version__)"

ARGS=("$@")
if [ "${BENCH_CARGO:-1}" != "0" ] && [[ " ${ARGS[*]-} " != *" --quick "* ]]; then
  echo "== cargo bench -p montelux-bench --bench bvh (Rust only, all threads and 1; 4 min limit) =="
  set +e
  timeout 240 cargo bench -p montelux-bench --bench bvh >"$TMP/cargo-bvh.log" 2>&1
  rc=$?
  set -e
  grep -E "triangles$|build:|Mr/s|^error" "$TMP/cargo-bvh.log" || true
  echo "   (exit status $rc)"
  export MONTELUX_RT_CARGO_LOG="$TMP/cargo-bvh.log" MONTELUX_RT_CARGO_RC=$rc
fi

echo "== benches/raytracing.py =="
if [[ " ${ARGS[*]-} " == *" --quick "* ]]; then
  out="${TMPDIR:-/tmp}/montelux-rt-quick"
  python benches/raytracing.py --out "$out" "$@"
  echo "quick run: see $out/RESULTS-raytracing.md (benches/RESULTS-raytracing.md is only written by the full run)"
else
  python benches/raytracing.py "$@"
fi
