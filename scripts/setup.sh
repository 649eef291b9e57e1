#!/usr/bin/env bash
# Everything a fresh Debian 12 machine needs: the packages, then a Release build with Ninja
# (ccache when present) in build/. Safe to run again: it only does what is missing.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install-deps.sh" --peers
cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$root/build"
