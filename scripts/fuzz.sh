#!/usr/bin/env bash
# Builds the libFuzzer harnesses of fuzz/ with clang (ASan + UBSan) in build-fuzz/ and runs each
# for the given time, seeded from the models, scenarios and test corpora.
#   scripts/fuzz.sh [SECONDS] [HARNESS...]   default 60 s each; harnesses: urdf_codegen,
#                                            scenario_yaml, simulate_gains (default all)
# Working corpora grow in build-fuzz/corpus/<harness>/; crashes, timeouts and OOMs land in
# build-fuzz/artifacts/<harness>/. Add every finding to tests/data/fuzz_regression/<harness>/.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-60}
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(urdf_codegen scenario_yaml simulate_gains)

scripts/install-deps.sh
if ! command -v clang++ >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a \
    >/dev/null 2>&1; then
  sudo_cmd=""
  [ "$(id -u)" = 0 ] || sudo_cmd=sudo
  $sudo_cmd apt-get install -y --no-install-recommends clang libclang-rt-dev
fi

dir=build-fuzz
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DFOPID_FUZZ=ON -DFOPID_BUILD_TESTS=OFF -DFOPID_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$dir" -j "$(nproc)" --target "${harnesses[@]/#/fuzz_}"

# Seeds: the committed inputs of the kind each harness reads, and every earlier finding.
seed_dirs() {
  case "$1" in
    urdf_codegen) echo models tests/data/good_urdf tests/data/bad_urdf tests/data/adversarial_urdf ;;
    scenario_yaml) echo scenarios tests/data/bad_scenarios ;;
    simulate_gains) echo fuzz/seeds/simulate_gains ;;
  esac
  echo "tests/data/fuzz_regression/$1"
}

# The text harnesses skip inputs above 16 KiB; the gains harness reads at most 83 bytes.
max_len() { if [ "$1" = simulate_gains ]; then echo 128; else echo 16384; fi; }

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
for h in "${harnesses[@]}"; do
  corpus=$dir/corpus/$h
  artifacts=$dir/artifacts/$h
  mkdir -p "$corpus" "$artifacts"
  seeds=()
  for d in $(seed_dirs "$h"); do
    [ -d "$d" ] && seeds+=("$d")
  done
  dict=()
  [ -f "fuzz/$h.dict" ] && dict=(-dict="fuzz/$h.dict")
  echo "== $h: $seconds s (corpus $corpus, seeds: ${seeds[*]:-none})"
  # -timeout: an input taking longer than 10 s is a finding (one input should take well under
  # one second); -rss_limit_mb: 2 GB per process. Fork mode keeps going after a finding.
  "$dir/bin/fuzz_$h" "$corpus" "${seeds[@]}" -max_total_time="$seconds" -timeout=10 \
    -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 -rss_limit_mb=2048 -max_len="$(max_len "$h")" -print_final_stats=1 -artifact_prefix="$artifacts/" \
    "${dict[@]}" 2>&1 | tee "$dir/fuzz_$h.log" | grep -v "^#[0-9]*\s*\(NEW\|REDUCE\|pulse\)\|NEW_FUNC" || true
done

findings=$(find "$dir/artifacts" -type f | sort)
if [ -n "$findings" ]; then
  echo "Findings (crash-*, timeout-*, oom-*, leak-*):"
  echo "$findings"
  exit 1
fi
echo "No findings."
