#!/usr/bin/env bash
# The ray-tracing benchmark: montelux's BVH vs Embree 4 (PyPI `embreex`), side by side.
# Makes its own virtual environment benches/.venv-rt (numpy, embreex, maturin; the project's
# .venv and benches/.venv are left alone), builds montelux in release mode from the repo root
# and installs the wheel there, runs the Rust-only `cargo bench -p montelux --bench bvh` if it
# finishes within its time limit, then benches/raytracing.py, which writes
# benches/RESULTS-raytracing.md. About 3-5 minutes on a 2-core machine (more when cargo has
# to compile montelux from scratch; before each of its two timed worker processes the Python
# part waits up to 60 s, `--max-wait`, for other jobs to leave the CPUs idle).
#
#   bash benches/raytracing.sh               # the full run
#   bash benches/raytracing.sh --quick       # smoke test: small sizes, writes to /tmp/montelux-rt-quick
#   BENCH_CARGO=0 bash benches/raytracing.sh # skip `cargo bench`
set -euo pipefail
cd "$(dirname "$0")/.."

export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 NUMEXPR_NUM_THREADS=1 \
  VECLIB_MAXIMUM_THREADS=1
unset RAYON_NUM_THREADS   # raytracing.py sets it per worker process

VENV=benches/.venv-rt
if [ ! -x "$VENV/bin/python" ]; then
  echo "== creating $VENV =="
  python3 -m venv "$VENV"
fi
. "$VENV/bin/activate"
if ! python -c "import numpy, embreex, maturin" >/dev/null 2>&1; then
  echo "== installing numpy, embreex, maturin into $VENV =="
  python -m pip install --quiet --upgrade pip
  python -m pip install --quiet "numpy>=1.21" "embreex==4.4.0.post1" "maturin>=1.5,<2"
fi

TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

echo "== building montelux (release wheel) =="
# target/ is shared with whatever else builds in this checkout; a concurrent build can
# replace target/maturin/ under maturin's feet, so try a few times.
built=0
for attempt in 1 2 3; do
  if maturin build --release --quiet -o "$TMP/wheel" >"$TMP/maturin.log" 2>&1; then
    built=1
    break
  fi
  echo "   maturin build failed (attempt $attempt): $(tail -n 1 "$TMP/maturin.log")"
  rm -rf "$TMP/wheel"
  sleep 5
done
if [ "$built" != 1 ]; then
  cat "$TMP/maturin.log"
  exit 1
fi
python -m pip install --quiet --force-reinstall --no-deps "$TMP"/wheel/montelux-*.whl
python -c "import montelux, embreex, sys; print('montelux', montelux.__version__, 'from', montelux.__file__); print('embreex', embreex.__version__)"

ARGS=("$@")
if [ "${BENCH_CARGO:-1}" != "0" ] && [[ " ${ARGS[*]-} " != *" --quick "* ]]; then
  echo "== cargo bench -p montelux --bench bvh (Rust only, all threads and 1; 4 min limit) =="
  set +e
  timeout 240 cargo bench -p montelux --bench bvh >"$TMP/cargo-bvh.log" 2>&1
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
