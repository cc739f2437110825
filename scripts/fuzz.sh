#!/usr/bin/env bash
# Builds the libFuzzer harnesses of fuzz/ with clang (ASan + UBSan) in build-fuzz/ and runs each
# for the given time, seeded from the models, scenarios, test corpora, fuzz/seeds/ and every
# earlier finding (tests/data/fuzz_regression/<harness>/).
#   scripts/fuzz.sh [SECONDS] [HARNESS...]       explore: default 60 s each; harnesses:
#                                                urdf_codegen, urdf_options, urdf_verify,
#                                                scenario_yaml, simulate_gains, number_table
#                                                (default all)
#   scripts/fuzz.sh 1800                         the fuzzing campaign: 30 minutes per harness
#                                                (docs/robustness.md, "Fuzzing campaigns")
#   scripts/fuzz.sh --ci [SECONDS] [HARNESS...]  the CI stage (.ci/run): default 120 s each
#                                                (or $FUZZ_SECONDS); exits 1 on any finding
# Harnesses run $FUZZ_PARALLEL at a time (default: nproc, so two at a time on a 2-core machine;
# the campaign of six harnesses takes three rounds of 30 minutes there), each for the full
# time. Explore mode runs one process per harness in fork mode and keeps going after a finding
# (-ignore_*=1), so one run collects them all. CI mode runs $FUZZ_JOBS fork-mode workers per
# harness (default: nproc / FUZZ_PARALLEL, at least 1: one worker each on 2 cores), stops a
# harness at its first crash, timeout (> 10 s), out-of-memory (> 2 GB RSS) or leak, prints
# every artifact and exits 1 if there was any (or if libFuzzer itself failed). $FUZZ_FLAGS is
# appended to libFuzzer's flags (e.g. FUZZ_FLAGS=-rss_limit_mb=10 to see the stage fail).
# Working corpora grow in build-fuzz/corpus/<harness>/; crashes, timeouts, OOMs and leaks land
# in build-fuzz/artifacts/<harness>/; logs: build-fuzz/fuzz_<harness>.log (CI mode: ci-corpus/,
# ci-artifacts/ (emptied at the start) and fuzz_ci_<harness>.log, so that it can run beside an
# exploring run); one line of figures per harness (seconds, executions, cov, ft, corpus size,
# artifacts) is printed and appended to build-fuzz/figures.txt. Add every finding to
# tests/data/fuzz_regression/<harness>/ (the normal test suite replays it).
set -euo pipefail
cd "$(dirname "$0")/.."

ci=0
if [ "${1:-}" = "--ci" ]; then
  ci=1
  shift
fi
if [ $ci = 1 ]; then default_seconds=${FUZZ_SECONDS:-120}; else default_seconds=60; fi
seconds=${1:-$default_seconds}
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] ||
  harnesses=(urdf_codegen urdf_options urdf_verify scenario_yaml simulate_gains number_table)
parallel=${FUZZ_PARALLEL:-$(nproc)}
[ "$parallel" -ge 1 ] || parallel=1
jobs=${FUZZ_JOBS:-$(($(nproc) / parallel))}
[ "$jobs" -ge 1 ] || jobs=1
read -r -a extra_flags <<<"${FUZZ_FLAGS:-}"

scripts/install-deps.sh # clang and libclang-rt-14-dev: the "fuzzing" group

dir=build-fuzz
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DFOPID_FUZZ=ON -DFOPID_BUILD_TESTS=OFF -DFOPID_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$dir" -j "$(nproc)" --target "${harnesses[@]/#/fuzz_}"

# Seeds: the committed inputs of the kind each harness reads, and every earlier finding.
seed_dirs() {
  case "$1" in
    urdf_codegen) echo models tests/data/good_urdf tests/data/bad_urdf tests/data/adversarial_urdf ;;
    urdf_options) echo fuzz/seeds/urdf_options ;;
    urdf_verify) echo fuzz/seeds/urdf_verify fuzz/seeds/urdf_options ;;
    scenario_yaml) echo scenarios tests/data/bad_scenarios ;;
    simulate_gains) echo fuzz/seeds/simulate_gains ;;
    number_table) echo fuzz/seeds/number_table ;;
  esac
  echo "tests/data/fuzz_regression/$1"
}

# The text harnesses skip inputs above 16 KiB; the gains harness reads at most 83 bytes.
max_len() { if [ "$1" = simulate_gains ]; then echo 128; else echo 16384; fi; }

# One line of figures from a log: libFuzzer's last status line ("#N DONE cov: C ft: F corp: K/S"
# without fork mode, "#N: cov: C ft: F corp: K ..." from the fork-mode parent) and, when
# printed (-print_final_stats=1 without fork mode), stat::number_of_executed_units.
figures() {
  awk -v h="$1" -v s="$2" '
    /^#[0-9]+.*cov: [0-9]+ ft: [0-9]+ corp: [0-9]+/ {
      last = $0; n = $1; sub(/^#/, "", n); sub(/:$/, "", n)
      for (i = 1; i <= NF; i++) { if ($i == "cov:") c = $(i+1); if ($i == "ft:") f = $(i+1); if ($i == "corp:") k = $(i+1) }
    }
    /^stat::number_of_executed_units:/ { u = $2 }
    END { if (u != "") n = u; sub(/\/.*/, "", k)
          printf "figures %s: %s s, %s executions, cov %s, ft %s, corpus %s inputs\n", h, s, n, c, f, k }
  ' "$3"
}

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
paths() { # corpus artifacts log of harness $1
  if [ $ci = 1 ]; then
    echo "$dir/ci-corpus/$1 $dir/ci-artifacts/$1 $dir/fuzz_ci_$1.log"
  else
    echo "$dir/corpus/$1 $dir/artifacts/$1 $dir/fuzz_$1.log"
  fi
}

# Runs harness $1 for $seconds; its exit status goes to LOG.status.
fuzz_one() {
  local h=$1 corpus artifacts log
  read -r corpus artifacts log <<<"$(paths "$h")"
  if [ $ci = 1 ]; then
    rm -rf "$artifacts"
    # Fork mode with $jobs workers; every kind of finding ends the harness's run (libFuzzer
    # ignores timeouts and OOMs in fork mode by default).
    mode=(-fork="$jobs" -ignore_crashes=0 -ignore_timeouts=0 -ignore_ooms=0)
  else
    mode=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
  fi
  mkdir -p "$corpus" "$artifacts"
  seeds=()
  for d in $(seed_dirs "$h"); do
    [ -d "$d" ] && seeds+=("$d")
  done
  dict=()
  [ -f "fuzz/$h.dict" ] && dict=(-dict="fuzz/$h.dict")
  case "$h" in urdf_options | urdf_verify) dict=(-dict=fuzz/urdf_codegen.dict) ;; esac
  echo "== $h: $seconds s, ${mode[0]} ${extra_flags[*]} (corpus $corpus, seeds: ${seeds[*]:-none})"
  # -timeout: an input taking longer than 10 s is a finding (one input should take well under
  # one second); -rss_limit_mb: 2 GB per process.
  status=0
  "$dir/bin/fuzz_$h" "$corpus" "${seeds[@]}" -max_total_time="$seconds" -timeout=10 \
    "${mode[@]}" -rss_limit_mb=2048 -max_len="$(max_len "$h")" -print_final_stats=1 \
    -artifact_prefix="$artifacts/" "${dict[@]}" "${extra_flags[@]}" >"$log" 2>&1 ||
    status=$?
  echo $status >"$log.status"
}

# Prints the end of harness $1's log and its figures; in CI mode records a finding in `failed`.
report_one() {
  local h=$1 corpus artifacts log status
  read -r corpus artifacts log <<<"$(paths "$h")"
  status=$(cat "$log.status" 2>/dev/null || echo 1)
  echo "== $h (log $log):"
  grep -v "^#[0-9]*\s*\(NEW\|REDUCE\|pulse\)\|NEW_FUNC\|^INFO: *[0-9]* files found" \
    "$log" | tail -n 40 || true
  echo "$(figures "$h" "$seconds" "$log"), $(find "$artifacts" -type f | wc -l) artifacts" |
    tee -a "$dir/figures.txt"
  if [ $ci = 1 ]; then
    found=$(find "$artifacts" -type f | sort)
    if [ "$status" -ne 0 ] || [ -n "$found" ]; then
      echo "FAIL $h: libFuzzer exited with $status; log $log"
      [ -z "$found" ] || echo "$found" | sed 's/^/artifact: /'
      failed+=("$h")
    else
      echo "ok $h: no finding"
    fi
  fi
}

# $parallel harnesses at a time, each for the full time; reports in the order of the list.
failed=()
for ((i = 0; i < ${#harnesses[@]}; i += parallel)); do
  batch=("${harnesses[@]:i:parallel}")
  pids=()
  for h in "${batch[@]}"; do
    fuzz_one "$h" &
    pids+=($!)
  done
  wait "${pids[@]}" || true
  for h in "${batch[@]}"; do
    report_one "$h"
  done
done

if [ $ci = 1 ]; then
  if [ ${#failed[@]} -gt 0 ]; then
    echo "Fuzzing found something in: ${failed[*]} (reproduce: $dir/bin/fuzz_HARNESS ARTIFACT;" \
      "then add the input to tests/data/fuzz_regression/HARNESS/)"
    exit 1
  fi
  echo "No findings."
  exit 0
fi

findings=$(find "$dir/artifacts" -type f | sort)
if [ -n "$findings" ]; then
  echo "Findings (crash-*, timeout-*, oom-*, leak-*):"
  echo "$findings"
  exit 1
fi
echo "No findings."
