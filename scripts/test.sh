#!/usr/bin/env bash
# Build everything and run all tests (Rust and Python). Creates .venv on first use.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/venv.sh
echo "== Rust tests (release-optimised) =="
if cargo nextest --version >/dev/null 2>&1; then
  cargo nextest run --workspace --exclude montelux-py --cargo-profile test
else
  cargo test --workspace --exclude montelux-py
fi
echo "== Python package (maturin, release) =="
maturin develop --release --quiet
echo "== Python tests =="
python -m pytest -q tests
