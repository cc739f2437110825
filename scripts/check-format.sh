#!/usr/bin/env bash
# Fails if any C++ source of the project differs from clang-format's output (.clang-format).
# Generated headers (generated/) are the emitter's output and are not formatted.
set -euo pipefail
cd "$(dirname "$0")/.."
files=$(git ls-files '*.cpp' '*.hpp' '*.hxx' ':!generated/*')
[ -n "$files" ] || exit 0
# shellcheck disable=SC2086
clang-format --dry-run -Werror $files
