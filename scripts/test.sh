#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test: once in an optimised
# build, once under AddressSanitizer and UndefinedBehaviorSanitizer; then the
# suites that run threads (label threads) under ThreadSanitizer; then every
# fuzz target briefly.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"$top/scripts/install-deps.sh"
jobs=$(nproc)

# Line tables (-g1) rather than full debug information: backtraces and
# sanitizer reports still name functions and lines, and the builds take a third
# less time. The sanitizer build is optimised at -O1, as AddressSanitizer
# advises: at -O2 -g it compiled nearly three times slower.
"$top/scripts/build.sh" "$top/build" -DTH_BUILD_BENCH=ON \
	-DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG"
ctest --test-dir "$top/build" --output-on-failure -j "$jobs"

# Sanitizers: the same suites, without the benchmarks.
# intercept_tls_get_addr=0: GCC 12's LeakSanitizer records the dynamic TLS
# blocks of dlopen()ed libraries (Mesa's, through libglvnd) by intercepting
# __tls_get_addr, and with Debian 12's glibc it can record a block with a
# garbage range (seen: "DTLS 44 at 0x551a-0x180000661c"); scanning it crashes
# the tracer at exit ("Tracer caught signal 11 ... LeakSanitizer has
# encountered a fatal error"). Whether it does depends on the heap layout, so
# the same command crashes every time or never. Without the interception only
# those dynamic TLS blocks go unscanned, as roots; every heap block, stack and
# static TLS is still checked for leaks.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:intercept_tls_get_addr=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
"$top/scripts/build.sh" "$top/build-asan" -DTH_SANITIZE=ON -DTH_BUILD_BENCH=OFF \
	-DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG"
ctest --test-dir "$top/build-asan" --output-on-failure -j "$jobs"

# ThreadSanitizer: only the suites that run threads, and what they link.
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$top/tests/tsan.supp"
cmake -S "$top" -B "$top/build-tsan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	-DTH_TSAN=ON -DTH_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" >/dev/null
cmake --build "$top/build-tsan" -j "$jobs" --target thread_tests
ctest --test-dir "$top/build-tsan" --output-on-failure -j "$jobs" -L threads

# libFuzzer: every fuzz target for 20 s from its seeds, two at a
# time, built with clang into build-fuzz/ (only the libraries the readers
# need); a crash, a leak or a timeout fails the run, and its input is kept in
# build-fuzz/crashes/. Longer runs: bench/fuzz.sh [SECONDS].
"$top/bench/fuzz.sh" -j "$jobs" 20
