#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz; clang with AddressSanitizer and
# UBSan) into build-fuzz/ and runs each for SECONDS (default 600) from its seed
# corpus, then prints a line per target: executions, coverage (edges), corpus
# size and faults found (crashes, leaks, timeouts, running out of memory). A
# fault's input is kept in build-fuzz/crashes/TARGET/; fix the reader and
# commit the input under tests/fuzz/regressions/TARGET/, where the ordinary
# test suite replays it. Exits non-zero when any target found one.
#   bench/fuzz.sh [-j JOBS] [SECONDS] [TARGET...]
# -j runs that many targets at once (default 1: one core each, so that the
# figures of a long run compare); scripts/test.sh runs every target briefly
# with -j set to the machine's cores.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
parallel=1
if [[ "${1:-}" == "-j" ]]; then
	parallel=$2
	shift 2
fi
seconds=${1:-600}
shift || true
build=${TH_FUZZ_BUILD:-$top/build-fuzz}
jobs=$(nproc)

cmake -S "$top" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DTH_FUZZ=ON \
	-DTH_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" >/dev/null
mkdir -p "$build"
if ! cmake --build "$build" -j "$jobs" --target fuzz_targets >"$build/build.log" 2>&1; then
	grep -E -A12 'error|FAILED' "$build/build.log" | head -60 >&2
	echo "fuzz: the fuzz targets did not build; see $build/build.log" >&2
	exit 1
fi

targets=("$@")
if ((${#targets[@]} == 0)); then
	for seeds in "$build"/tests/fuzz/*.seeds; do
		targets+=("$(basename "$seeds" .seeds)")
	done
fi

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

# Runs target $1 and writes its table row to $build/fuzz-$1.row; a failure
# also writes $build/fuzz-$1.failed.
fuzz_one() {
	local name=$1
	local corpus=$build/fuzz-corpus/$name crashes=$build/crashes/$name
	local log=$build/fuzz-$name.log
	rm -f "$build/fuzz-$name.failed"
	mkdir -p "$corpus" "$crashes"
	# The seeds: committed fixture files and seed folders, copied under unique names.
	while IFS= read -r seed; do
		[[ -n "$seed" ]] || continue
		if [[ -d "$seed" ]]; then
			cp -f "$seed"/* "$corpus"/ 2>/dev/null || true
		else
			cp -f "$seed" "$corpus/$(basename "$(dirname "$seed")")-$(basename "$seed")"
		fi
	done <"$build/tests/fuzz/$name.seeds"
	local dict=()
	[[ -f "$top/tests/fuzz/$name.dict" ]] && dict=(-dict="$top/tests/fuzz/$name.dict")
	local status=0
	"$build/tests/fuzz/fuzz_$name" "$corpus" "${dict[@]}" -max_total_time="$seconds" \
		-rss_limit_mb=2048 -timeout=10 -print_final_stats=1 -artifact_prefix="$crashes/" \
		>"$log" 2>&1 || status=$?
	local execs edges size found
	execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
	edges=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo 0)
	size=$(find "$corpus" -type f | wc -l)
	# slow-unit-* files are libFuzzer's note of an input slower than 10 s, not
	# a fault; crash-, leak-, timeout- and oom- files are faults.
	found=$(find "$crashes" -type f ! -name 'slow-unit-*' | wc -l)
	printf '%-16s %12s %8s %8s %8s\n' "$name" "${execs:-0}" "${edges:-0}" "$size" "$found" \
		>"$build/fuzz-$name.row"
	if ((status != 0 || found > 0)); then
		echo "fuzz: $name failed (exit $status); see $log and $crashes/" >"$build/fuzz-$name.failed"
	fi
}

running=0
for name in "${targets[@]}"; do
	fuzz_one "$name" &
	running=$((running + 1))
	if ((running >= parallel)); then
		wait -n || true
		running=$((running - 1))
	fi
done
wait

failed=0
printf '%-16s %12s %8s %8s %8s\n' target executions edges corpus crashes
for name in "${targets[@]}"; do
	cat "$build/fuzz-$name.row"
	if [[ -f "$build/fuzz-$name.failed" ]]; then
		cat "$build/fuzz-$name.failed" >&2
		tail -n 40 "$build/fuzz-$name.log" >&2
		failed=1
	fi
done
exit $failed
