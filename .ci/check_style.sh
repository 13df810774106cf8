#!/usr/bin/env bash
# Style gates, run by .ci/run before the build: every C++ file formatted by the repository's
# .clang-format (clang-format 14, Debian 12), and the size rules of docs/ARCHITECTURE.md (no file in
# lib/, cli/, bench/ over 600 lines, no function over 80 lines but the listed SIMD loops).
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.h' '*.cc' '*.inl')
clang-format --dry-run -Werror "${files[@]}"
echo "check_style: ${#files[@]} files formatted"
python3 scripts/check_sizes.py
