#!/usr/bin/env bash
# Check, build everything and run all tests (Rust and Python). Creates .venv on first use.
#
# Everything is built once, in the release profile and the one target directory that
# `make render` and the Python build (maturin) use too, so a fresh clone compiles the engine
# once for the binary and the Python module (plus the test harnesses).
#
# Tests that need the shared validation set (../shared/scenes) skip in a plain clone, and
# the run ends with one line saying how many; MONTELUX_REQUIRE_SHARED=1 (CI) makes them
# required instead (crates/montelux-testdata, tests/conftest.py).
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/venv.sh
skip_log="$(mktemp)"
trap 'rm -f "$skip_log"' EXIT
export MONTELUX_SKIP_LOG="$skip_log"
echo "== Python lint, format and types (ruff, mypy: pyproject.toml's [tool.ruff], [tool.mypy]) =="
ruff check .
ruff format --check .
mypy  # --strict: the package against its stubs (python/montelux/_core.pyi) and tests/typed_example.py
echo "== Rust tests (release profile, shared with make render and the Python build) =="
if cargo nextest --version >/dev/null 2>&1; then
  cargo nextest run --workspace --exclude montelux-py --exclude montelux-bench --cargo-profile release --no-fail-fast
else
  cargo test --release --workspace --exclude montelux-py --exclude montelux-bench --no-fail-fast
fi
echo "== Python package (maturin, release) =="
maturin develop --release --quiet
echo "== The stubs against the built module (mypy.stubtest) =="
python -m mypy.stubtest montelux._core --allowlist tests/stubtest-allowlist.txt
echo "== Python tests =="
python -m pytest -q tests
skipped=$(cut -d: -f1,2 "$skip_log" | sort -u | wc -l)
if [ "$skipped" -gt 0 ]; then
  echo "note: $skipped Rust tests skipped: they need the shared validation set ../shared/scenes, absent in this clone (CI requires it: MONTELUX_REQUIRE_SHARED=1)"
fi
