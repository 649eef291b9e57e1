#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer (docs/hardening.md):
# builds build-asan (-DSEMAP_SANITIZE=ON; ccache keeps a rebuild short) and runs the unit
# tests, or with --all every test. CI runs the unit tests: the e2e suite under ASan takes about
# three times its normal 5 minutes on 2 cores.
# Usage: scripts/sanitize.sh [--all]
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -G Ninja -S . -B build-asan -DSEMAP_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSEMAP_BUILD_BENCHMARKS=OFF >/dev/null
ninja -C build-asan
# Leaks inside Debian's libraries on their error paths are theirs (fuzz/lsan.supp).
export LSAN_OPTIONS=suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0  # the used-suppression table would be more stderr lines
export UBSAN_OPTIONS=print_stacktrace=1
if [[ "${1:-}" == "--all" ]]; then
  ctest --test-dir build-asan --output-on-failure -j2
else
  build-asan/bin/unit_tests --gtest_brief=1
  build-asan/bin/pcl_compat_tests --gtest_brief=1
fi
