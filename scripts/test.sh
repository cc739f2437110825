#!/usr/bin/env bash
# Installs the dependencies, builds the project and runs the whole test suite.
#   scripts/test.sh              Release build in build/, every test
#   scripts/test.sh --sanitize   Debug-info build under AddressSanitizer + UBSan in build-asan/
#   scripts/test.sh --tsan       ThreadSanitizer build in build-tsan/: only the tuner tests (the
#                                parallel batch evaluation, its thread pool, the runs and the
#                                refinements side by side) and what they need
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
tests=()
if [ "${1:-}" = "--sanitize" ]; then
  dir=build-asan
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFOPID_SANITIZE=ON \
    -DFOPID_BUILD_BENCHMARKS=OFF >/dev/null
elif [ "${1:-}" = "--tsan" ]; then
  dir=build-tsan
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFOPID_TSAN=ON \
    -DFOPID_BUILD_BENCHMARKS=OFF >/dev/null
  tests=(--target test_tuner test_side_by_side test_refine_side_by_side)
else
  dir=build
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$dir" -j "$(nproc)" "${tests[@]}"
export ASAN_OPTIONS=abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
if [ "${1:-}" = "--tsan" ]; then
  # Every report fails the run (exitcode), except the documented ones of tests/tsan.supp, which
  # lie inside prebuilt, uninstrumented libraries.
  export TSAN_OPTIONS="halt_on_error=1 exitcode=66 second_deadlock_stack=1 suppressions=$PWD/tests/tsan.supp"
  # Only test_tuner, test_side_by_side and test_refine_side_by_side are built: the other gtest
  # binaries appear as <name>_NOT_BUILT placeholders; the plain ctest entries need what is not built: the paper's end-to-end test the fopid
  # executable, the mpirun tests of tests/mpi (mpi.*) their own executable (they run in the
  # Release and ASan stages).
  ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" \
    -E '_NOT_BUILT$|^clang_format$|^PaperCommand\.|^mpi\.'
else
  ctest --test-dir "$dir" --output-on-failure -j "$(nproc)"
fi
