#!/usr/bin/env bash
# Fuzz smoke test: build every fuzz target (as run.sh does: stable Rust, libFuzzer through
# libfuzzer-sys, SanitizerCoverage flags) and run each for a few seconds from its seeds
# (fuzz/seeds/TARGET, copied to a fresh corpus under fuzz/target/smoke-corpus: the smoke does not grow fuzz/corpus).
# Fails on the first crash, panic, hang (-timeout) or allocation over -rss_limit_mb; a
# finding is left in fuzz/artifacts/TARGET/ for `fuzz/run.sh TARGET 0 FILE` to replay.
#   usage: fuzz/smoke.sh [SECONDS per target, default 8]
# About 10 s a target once built (10 targets: ~1.9 min on 2 cores); a cold build of the fuzz
# workspace (its own target folder) adds several minutes, a warm one seconds.
set -euo pipefail
cd "$(dirname "$0")"
secs=${1:-8}
./run.sh --build-all
triple=$(rustc -vV | sed -n 's/^host: //p')
corpora=target/smoke-corpus
rm -rf "$corpora"
mkdir -p target/empty-base
failed=()
for target in obj ply serialized mitsuba_xml_parse mitsuba_xml exr pfm ldr film_state vol; do
  binary=$target
  base=()
  if [ "$target" = mitsuba_xml_parse ]; then
    binary=mitsuba_xml
    base=(env MONTELUX_FUZZ_BASE="$PWD/target/empty-base")
  fi
  mkdir -p "$corpora/$target" "artifacts/$target"
  cp seeds/"$binary"/* "$corpora/$target/"
  start=$(date +%s)
  if "${base[@]}" "target/$triple/release/$binary" "$corpora/$target" -artifact_prefix="artifacts/$target/" \
      -max_total_time="$secs" -max_len=65536 -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
      >"$corpora/$target.log" 2>&1; then
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$corpora/$target.log")
    echo "fuzz smoke: $target ok ($runs runs in $(( $(date +%s) - start )) s)"
  else
    echo "fuzz smoke: $target FAILED (log: fuzz/$corpora/$target.log)"
    tail -n 30 "$corpora/$target.log"
    failed+=("$target")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz smoke: failures in ${failed[*]}"
  exit 1
fi
echo "fuzz smoke: all targets ok"
