# Sourced by the benchmark scripts (benches/run.sh, raytracing.sh, render.sh): the shared
# steps of making a bench virtual environment and installing a release build of montelux
# into it.
#
#   bench_venv DIR "import check" pip-requirement...   # create DIR if needed, activate, install
#   bench_build_wheel                                  # maturin build (the dist profile), install into the venv

# The benchmarks build the `dist` profile (fat LTO), not the everyday `release` one.
export BENCH_PROFILE="${BENCH_PROFILE:-dist}"

export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 NUMEXPR_NUM_THREADS=1 \
  VECLIB_MAXIMUM_THREADS=1

bench_venv() {
  local venv=$1 check=$2
  shift 2
  if [ ! -x "$venv/bin/python" ]; then
    echo "== creating $venv =="
    python3 -m venv "$venv"
  fi
  # shellcheck disable=SC1091
  . "$venv/bin/activate"
  if ! python -c "$check" >/dev/null 2>&1; then
    echo "== installing $* into $venv =="
    python -m pip install --quiet --upgrade pip
    python -m pip install --quiet "$@"
  fi
}

# Builds the release wheel (in $CARGO_TARGET_DIR, or target/) and installs it into the active
# venv. A concurrent build in the same target folder can replace target/maturin/ under
# maturin's feet, so it tries a few times.
bench_build_wheel() {
  local tmp
  tmp=$(mktemp -d)
  echo "== building montelux (release wheel) =="
  local built=0 attempt
  for attempt in 1 2 3; do
    if maturin build --profile "$BENCH_PROFILE" --quiet -o "$tmp/wheel" >"$tmp/maturin.log" 2>&1; then
      built=1
      break
    fi
    echo "   maturin build failed (attempt $attempt): $(tail -n 1 "$tmp/maturin.log")"
    rm -rf "$tmp/wheel"
    sleep 5
  done
  if [ "$built" != 1 ]; then
    cat "$tmp/maturin.log"
    rm -rf "$tmp"
    return 1
  fi
  python -m pip install --quiet --force-reinstall --no-deps "$tmp"/wheel/montelux-*.whl
  rm -rf "$tmp"
  python -c "import montelux; print('montelux', montelux.__version__, 'from', montelux.__file__)"
}
