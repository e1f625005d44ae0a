#!/usr/bin/env bash
# Configures and builds talkinghead into build/ (or $1), passing extra CMake
# arguments through: scripts/build.sh build-asan -DTH_SANITIZE=ON
# TH_BUILD_TARGETS="talkinghead ..." builds only those targets (and what they
# link); by default everything, the tests and benchmarks too.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
dir=${1:-$top/build}
shift || true
cmake -S "$top" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >/dev/null
# shellcheck disable=SC2086 # a list of target names
cmake --build "$dir" -j "$(nproc)" ${TH_BUILD_TARGETS:+--target $TH_BUILD_TARGETS}
