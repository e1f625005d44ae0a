#!/usr/bin/env bash
# Configures and builds talkinghead into build/ (or $1), passing extra CMake
# arguments through: scripts/build.sh build-asan -DTH_SANITIZE=ON
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
dir=${1:-$top/build}
shift || true
cmake -S "$top" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >/dev/null
cmake --build "$dir" -j "$(nproc)"
