#!/usr/bin/env bash
# Builds the libFuzzer targets with clang and runs each for a bounded time.
# Usage: tests/fuzz/run_fuzzers.sh [build-dir] [seconds-per-target]
# Seeds: the heads of the shared datasets' RINEX files (and their Hatanaka compressions), copied into
# the build tree only. A crash leaves its reproducer in <build-dir>/artifacts/ and fails the run.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$here/build-fuzz}"
seconds="${2:-60}"
shared="${GSS_SHARED_DIR:-$here/../shared}"

cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DGSS_FUZZ=ON -DGSS_BUILD_TESTS=OFF >/dev/null
targets=$(cd "$here/tests/fuzz" && ls fuzz_*.cpp | sed 's/\.cpp$//')
cmake --build "$build" -j2 --target $targets

mkdir -p "$build/artifacts"
seed() {  # seed <target> <files...>: first 32 KiB of each file
  local dir="$build/corpus/$1"; shift
  mkdir -p "$dir"
  for f in "$@"; do [ -f "$f" ] && head -c 32768 "$f" > "$dir/$(basename "$f")"; done
}
if [ -d "$shared/datasets" ]; then
  obs_files=$(find "$shared/datasets" -type f \( -name '*.obs' -o -name '*.[0-9][0-9][oO]' \))
  nav_files=$(find "$shared/datasets" -type f \( -name '*.nav' -o -name '*.[0-9][0-9][nNgGlLpP]' \))
  seed fuzz_rinex_obs $obs_files
  seed fuzz_rinex_nav $nav_files
  # Hatanaka seeds: compress the heads of the obs files with our own encoder when the CLI exists.
  mkdir -p "$build/corpus/fuzz_hatanaka"
  if [ -x "$here/build/apps/gssrtk/gssrtk" ]; then
    for f in $obs_files; do
      tmp="$build/corpus/tmp.$(basename "$f")"
      head -n 3000 "$f" > "$tmp"
      "$here/build/apps/gssrtk/gssrtk" convert --to crx --in "$tmp" --out "$build/corpus/fuzz_hatanaka/$(basename "$f").crx" \
        >/dev/null 2>&1 || true
      rm -f "$tmp"
    done
  fi
else
  if [ -n "${CI:-}" ]; then echo "run_fuzzers: shared datasets missing at $shared (needed in CI)"; exit 1; fi
  echo "run_fuzzers: shared datasets not found at $shared; fuzzing from empty corpora"
fi

status=0
for t in $targets; do
  mkdir -p "$build/corpus/$t"
  echo "fuzz: $t for ${seconds}s"
  if ! "$build/tests/fuzz/$t" "$build/corpus/$t" -max_total_time="$seconds" -max_len=65536 -timeout=10 \
        -rss_limit_mb=2048 -artifact_prefix="$build/artifacts/$t-" -print_final_stats=1 2> "$build/$t.log"; then
    echo "fuzz: $t FAILED (see $build/$t.log)"; tail -40 "$build/$t.log"; status=1
  else
    grep -E "stat::number_of_executed_units|cov:" "$build/$t.log" | tail -2
  fi
done
exit $status
