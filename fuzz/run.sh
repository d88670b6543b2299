#!/usr/bin/env bash
# Build the fuzz targets with libFuzzer on stable Rust (the flags cargo-fuzz passes for
# `-s none`: SanitizerCoverage with inline 8-bit counters and comparison tracing) and run
# one of them.   usage: fuzz/run.sh TARGET [SECONDS] [extra libFuzzer flags]
#   TARGET: obj | ply | serialized | mitsuba_xml | mitsuba_xml_parse | exr | pfm | ldr | film_state | vol
#   corpus: fuzz/corpus/TARGET (seeded from fuzz/seeds)
#   crashes land in fuzz/artifacts/TARGET/; replay one with: fuzz/run.sh TARGET 0 FILE
#   fuzz/run.sh --build-all   builds every target and runs none (fuzz/smoke.sh uses it)
set -euo pipefail
cd "$(dirname "$0")"
target=${1:?usage: run.sh obj|ply|serialized|mitsuba_xml|mitsuba_xml_parse|exr|pfm|ldr|film_state|vol|--build-all [seconds] [libFuzzer flags]}
secs=${2:-60}
shift $(( $# < 2 ? $# : 2 ))
triple=$(rustc -vV | sed -n 's/^host: //p')
export RUSTFLAGS="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
 -Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
 -Cllvm-args=-sanitizer-coverage-trace-compares --cfg fuzzing"
if [ "$target" = --build-all ]; then
  exec cargo build --release --target "$triple" --bins
fi
# mitsuba_xml_parse: the mitsuba_xml binary with an empty base folder (every file an input
# names is missing), its own corpus and artifacts.
binary=$target
if [ "$target" = mitsuba_xml_parse ]; then
  binary=mitsuba_xml
  export MONTELUX_FUZZ_BASE="$PWD/target/empty-base"
  mkdir -p "$MONTELUX_FUZZ_BASE"
fi
cargo build --release --target "$triple" --bin "$binary"
bin=target/$triple/release/$binary
mkdir -p "corpus/$target" "artifacts/$target"
seeds=$binary
cp -n seeds/"$seeds"/* "corpus/$target/" 2>/dev/null || true
# The shared validation scenes seed the corpus too (read from ../shared, never copied into
# the repository).
shared=../../shared/scenes
case "$target" in
  obj) ext=obj ;; ply) ext=ply ;; serialized) ext=serialized ;; mitsuba_xml*) ext=xml ;;
  exr) ext=exr ;; pfm) ext=pfm ;; vol) ext=vol ;;
  *) ext="" ;;  # ldr: its inputs start with a format byte, the shared files do not
esac
if [ -d "$shared" ] && [ -n "$ext" ]; then
  find "$shared" -name "*.$ext" -size -200k | while read -r f; do
    cp -n "$f" "corpus/$target/shared_$(echo "$f" | tr '/' '_')" 2>/dev/null || true
  done
fi
if [ "$secs" = 0 ]; then exec "$bin" "$@"; fi
exec "$bin" "corpus/$target" -artifact_prefix="artifacts/$target/" -max_total_time="$secs" \
  -max_len=65536 -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 "$@"
