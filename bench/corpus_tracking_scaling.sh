#!/bin/sh
# How corpus tracking scales with the cores: `talkinghead track --corpus` on the
# same corpus with 1 worker, then with every core, in one run. Prints JSON with
# the wall time of each and the speed-up. Not a test: timings depend on the machine.
#
#   bench/corpus_tracking_scaling.sh TALKINGHEAD [TAKES] [OUT.json]
#
# TAKES fixture takes are generated in a temporary folder (default 24), a model is
# trained on 30 of their frames, and the corpus is tracked twice.
set -eu
th=${1:?usage: corpus_tracking_scaling.sh TALKINGHEAD [TAKES] [OUT.json]}
takes=${2:-24}
out=${3:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT INT TERM
cores=$(nproc)

"$th" fixture --out "$work/c" --takes "$takes" --seed 3 -q >/dev/null
"$th" train --corpus "$work/c" --count 30 --out "$work/m" >/dev/null

run() { # workers -> wall seconds and frames/s printed by track
	start=$(date +%s.%N)
	line=$("$th" track --corpus "$work/c" --model "$work/m" --threads "$1" -q)
	end=$(date +%s.%N)
	frames=$(echo "$line" | sed -n 's/^\([0-9]*\) frames tracked.*/\1/p')
	echo "$(awk "BEGIN { print $end - $start }") $frames"
}
set -- $(run 1)
t1=$1
frames=$2
set -- $(run "$cores")
tn=$1
json=$(printf '{"takes": %s, "frames": %s, "cores": %s, "seconds_1_worker": %.3f, "seconds_all_cores": %.3f, "speedup": %.3f}\n' \
	"$takes" "$frames" "$cores" "$t1" "$tn" "$(awk "BEGIN { print $t1 / $tn }")")
echo "$json"
if [ -n "$out" ]; then
	echo "$json" >"$out.tmp" && mv "$out.tmp" "$out"
fi
