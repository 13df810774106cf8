#!/usr/bin/env bash
# Sanitizers and fuzzing: the README's third quick-start command, run by .ci/run after the tests.
#
# 1. Configures a separate build (build-asan) with clang, AddressSanitizer + UndefinedBehaviorSanitizer
#    (VDBNOISE_SANITIZE, every report fatal) and the libFuzzer targets (VDBNOISE_FUZZ), and builds
#    only what is checked: the library, the CLI, the unit, bad-input and stress test programs
#    (not TestHeaders, which only compiles headers) and the two fuzzers.
# 2. Runs the unit, bad-input and stress suites (ctest -L 'unit|badinput|stress'; the 512³ load
#    tests are left out, their memory figures mean nothing under ASan). Reports are written to
#    files, so that those of child processes are seen too; any report fails the run, except those
#    of the child in which vdbnoise::validateVdb reads an untrusted .vdb (VdbFile.h: OpenVDB may
#    crash on a corrupt file there, and that crash is turned into an error), which are counted.
# 3. Runs each fuzzer for FUZZ_SECONDS (default 60) from its seed corpus in tests/fuzz/corpus, with
#    a dictionary; a crash, leak, sanitizer report or timeout fails the run (the input is kept
#    in build-asan/fuzz/artifacts).
#
# Environment: SANITIZE_BUILD_DIR (default build-asan), FUZZ_SECONDS (default 60), JOBS (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
build=${SANITIZE_BUILD_DIR:-build-asan}
fuzz_seconds=${FUZZ_SECONDS:-60}
jobs=${JOBS:-2}
t0=$(date +%s)
phase() { echo "sanitize: $* ($(( $(date +%s) - t0 )) s)"; }

# ---- 1. build ----------------------------------------------------------------------------------
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DVDBNOISE_SANITIZE=ON -DVDBNOISE_FUZZ=ON -DVDBNOISE_BUILD_BENCH=OFF -DVDBNOISE_BUILD_EXAMPLES=OFF
targets=(vdbnoise_cli FuzzScene FuzzSampleCsv)
for label in unit badinput stress; do
  while read -r t; do
    [[ -n "$t" && "$t" != TestHeaders ]] && targets+=("$t")
  done < "$build/tests/targets-$label.txt"
done
mapfile -t targets < <(printf '%s\n' "${targets[@]}" | awk '!seen[$0]++')
phase "building ${targets[*]}"
cmake --build "$build" -j"$jobs" --target "${targets[@]}"
phase "built"

# ---- 2. suites under the sanitizers -------------------------------------------------------------
logs="$root/$build/sanitizer-logs"
rm -rf "$logs" && mkdir -p "$logs"
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_leaks=1:strict_init_order=1:check_initialization_order=1:detect_stack_use_after_return=1:log_path=$logs/asan"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$logs/ubsan"
export LSAN_OPTIONS="suppressions=$root/.ci/lsan.supp:print_suppressions=0"
suite_status=0
ctest --test-dir "$build" -L 'unit|badinput|stress' -E '^Load\.' --no-tests=error --output-on-failure -j"$jobs" || suite_status=$?
phase "suites done (ctest exit $suite_status)"

# Empty files are only opened, not written (the reading child asks for the report path).
find "$logs" -type f -empty -delete
contained=()
fatal=()
for f in "$logs"/*; do
  [[ -e "$f" ]] || continue
  if [[ "$f" == *.vdb-reader.* ]]; then contained+=("$f"); else fatal+=("$f"); fi
done
echo "sanitize: sanitizer reports: ${#fatal[@]} in our processes, ${#contained[@]} in validateVdb's reading child"
for f in "${contained[@]}"; do  # kind of report and the first OpenVDB function on its stack
  kind=$(sed -n 's/^SUMMARY: [A-Za-z]*Sanitizer: \([^ ]*\).*/\1/p' "$f" | head -1)
  where=$(grep -m1 -o 'openvdb::v[0-9_]*::[A-Za-z_:]*' "$f" || echo '?')
  echo "${kind:-?} in $where"
done | sort | uniq -c | sed 's/^ */sanitize:   contained: /'
for f in "${fatal[@]}"; do
  echo "---- $f"
  head -60 "$f"
done
if [[ $suite_status -ne 0 || ${#fatal[@]} -ne 0 ]]; then
  echo "sanitize: FAILED (sanitized suites)"
  exit 1
fi

# ---- 3. fuzzing ---------------------------------------------------------------------------------
unset ASAN_OPTIONS UBSAN_OPTIONS
export ASAN_OPTIONS="detect_leaks=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
fuzz_dir="$root/$build/fuzz"
mkdir -p "$fuzz_dir/artifacts"
fuzz_status=0
for spec in "FuzzScene scene" "FuzzSampleCsv csv"; do
  read -r fuzzer corpus <<< "$spec"
  work="$fuzz_dir/$corpus"  # grows between runs; the seeds stay untouched in tests/fuzz/corpus
  mkdir -p "$work"
  status=0
  "$build/tests/fuzz/$fuzzer" -max_total_time="$fuzz_seconds" -max_len=4096 -timeout=10 \
    -rss_limit_mb=2560 -print_final_stats=1 -dict="tests/fuzz/$corpus.dict" \
    -artifact_prefix="$fuzz_dir/artifacts/$fuzzer-" "$work" "tests/fuzz/corpus/$corpus" \
    > "$fuzz_dir/$fuzzer.log" 2>&1 || status=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$fuzz_dir/$fuzzer.log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$fuzz_dir/$fuzzer.log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$fuzz_dir/$fuzzer.log" | tail -1 || true)
  echo "sanitize: $fuzzer: exit $status, ${execs:-?} executions (${rate:-?}/s), $cov, corpus $(ls "$work" | wc -l) inputs"
  if [[ $status -ne 0 ]]; then
    tail -60 "$fuzz_dir/$fuzzer.log"
    fuzz_status=1
  fi
done
phase "fuzzing done"
if [[ $fuzz_status -ne 0 ]]; then
  echo "sanitize: FAILED (fuzzing; inputs in $fuzz_dir/artifacts)"
  exit 1
fi
echo "sanitize: OK"
