#!/usr/bin/env bash
# The render benchmark of issue 6: montelux vs Mitsuba 3 (scalar_rgb and llvm_ad_rgb), side by
# side on this machine. Makes its own virtual environment benches/.venv-render (mitsuba 3.9.1,
# numpy, matplotlib, maturin; the project's .venv and the other bench venvs are left alone),
# makes sure Debian's libllvm19 is there for Mitsuba's LLVM variant (apt-get; without it only
# scalar_rgb runs), builds montelux in release mode (the CLI binary and the Python wheel,
# installed into the venv), then runs benches/render.py, which writes
# benches/RESULTS-render.md, benches/render_error_vs_time.png and benches/results-render.json.
# About 15-20 minutes on a 2-core machine (plus the build, and the references the first time;
# they and the 1M-triangle mesh are cached in benches/.cache/).
#
#   bash benches/render.sh            # the full run
#   bash benches/render.sh --quick    # smoke test: tiny sizes, writes to /tmp/montelux-render-quick
#   bash benches/render.sh --no-llvm  # Mitsuba scalar_rgb only
set -euo pipefail
cd "$(dirname "$0")/.."
. benches/common.sh
unset RAYON_NUM_THREADS   # render.py sets it per worker process

export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"
bench_venv benches/.venv-render "import mitsuba, numpy, matplotlib, maturin" \
  "mitsuba==3.9.1" "numpy>=1.21" "matplotlib>=3.5" "maturin>=1.5,<2"

ARGS=("$@")
# Mitsuba's llvm_ad_rgb loads libLLVM at run time: Debian's libllvm19 is found without
# DRJIT_LIBLLVM_PATH (LLVM 15 aborts on the first kernel, LLVM 14 is refused as too old).
llvm_lib() { ls /usr/lib/x86_64-linux-gnu/libLLVM.so.19* /usr/lib/*/libLLVM-19.so* /usr/lib/llvm-19/lib/libLLVM*.so* 2>/dev/null | head -n 1; }
if [[ " ${ARGS[*]-} " != *" --no-llvm "* ]]; then
  if [ -z "$(llvm_lib)" ]; then
    echo "== installing libllvm19 (apt-get) for Mitsuba's llvm_ad_rgb =="
    { apt-get install -y -q libllvm19 >/dev/null 2>&1 || { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q libllvm19 >/dev/null 2>&1; }; } || true
  fi
  if [ -n "$(llvm_lib)" ] && python -c "import mitsuba as mi; mi.set_variant('llvm_ad_rgb'); mi.load_dict({'type': 'scene'})" >/dev/null 2>&1; then
    export MONTELUX_BENCH_LIBLLVM="$(llvm_lib)"
    echo "   libLLVM for Mitsuba: $MONTELUX_BENCH_LIBLLVM"
  else
    echo "!! libllvm19 could not be installed or Mitsuba's llvm_ad_rgb does not start: running Mitsuba scalar_rgb only."
    echo "!! (install it with 'apt-get install -y libllvm19' to compare with llvm_ad_rgb too)"
    ARGS+=("--no-llvm")
  fi
fi

echo "== building montelux (release CLI) =="
cargo build --profile "$BENCH_PROFILE" --quiet -p montelux-cli
bench_build_wheel

echo "== benches/render.py =="
python benches/render.py "${ARGS[@]}"
