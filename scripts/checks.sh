#!/usr/bin/env bash
# Code-quality gates beside the tests (run by .ci/run after `make test`):
#   rustfmt   cargo fmt --check (rustfmt.toml: width 160)
#   clippy    every target of the workspace, warnings are errors ([workspace.lints])
#   fuzz      a short run of every fuzz target from its seeds (fuzz/smoke.sh)
# The Python gates (ruff, ruff format, mypy --strict on the stubs) run in scripts/test.sh.
#   usage: scripts/checks.sh [fmt|clippy|fuzz ...]   (default: all three)
set -euo pipefail
cd "$(dirname "$0")/.."
steps=("$@")
[ ${#steps[@]} -gt 0 ] || steps=(fmt clippy fuzz)
for step in "${steps[@]}"; do
  start=$(date +%s)
  case "$step" in
    fmt)
      echo "== cargo fmt --check =="
      cargo fmt --all --check
      (cd fuzz && cargo fmt --all --check) ;;
    clippy)
      echo "== cargo clippy (all targets, -D warnings) =="
      cargo clippy --workspace --all-targets --release -- -D warnings ;;
    fuzz)
      echo "== fuzz smoke (each target a few seconds) =="
      bash fuzz/smoke.sh "${FUZZ_SMOKE_SECONDS:-5}" ;;
    *) echo "scripts/checks.sh: unknown step '$step' (fmt, clippy or fuzz)" >&2; exit 2 ;;
  esac
  echo "$step: ok in $(( $(date +%s) - start )) s"
done
