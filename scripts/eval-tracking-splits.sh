#!/usr/bin/env bash
# The tracking development splits of docs/tracking.md ("The protocol"), with
# the protocol beside them: on FGNET's talking face, five splits inside frames
# 0-499 (A, B and C score frames after their training frames, D and E frames
# before them), which choose the tracker's defaults, and the protocol (train
# on 0-499, score 500-999), which chooses nothing.
#   scripts/eval-tracking-splits.sh [WORKDIR] [eval track options...]
# (default WORKDIR out/eval-tracking-splits; the options go to every run, e.g.
# --shape-prior 100). The data comes from $TH_DATA_DIR or ../shared/data
# beside the source tree. Needs a build in build/; about 20 s on 2 cores.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
th=${TH_BIN:-$top/build/app/talkinghead}
work=${1:-$top/out/eval-tracking-splits}
shift || true
data=${TH_DATA_DIR:-$top/../shared/data}
video=$data/franck/franck.webm
truth=$data/franck/points-dev
for f in "$video" "$truth"; do
	if [ ! -e "$f" ]; then
		echo "eval-tracking-splits: $f is missing: set TH_DATA_DIR to the folder" \
			"that holds franck/ (../shared/data)" >&2
		exit 2
	fi
done
# Only a folder this script made (or an empty or missing one) is replaced.
if [ -e "$work" ] && [ -n "$(ls -A "$work")" ] && [ ! -f "$work/.eval-tracking-splits" ]; then
	echo "eval-tracking-splits: $work exists and was not made by this script; not replaced" >&2
	exit 2
fi
rm -rf "$work"
mkdir -p "$work"
touch "$work/.eval-tracking-splits"

# name, training range, scored range
splits=(
	"A 0-249 250-499"
	"B 0-332 333-499"
	"C 0-166 167-499"
	"D 250-499 0-249"
	"E 167-499 0-166"
	"protocol 0-499 500-999"
)
run() {
	"$th" eval track --video "$video" --truth "$truth" --truth-scale 0.5 --iod 31,36 \
		--train-range "$2" --score-range "$3" --json "$work/$1.json" "${@:4}" \
		>"$work/$1.log" 2>&1
}
# Two at a time: each run uses one core.
pids=()
for s in "${splits[@]}"; do
	# shellcheck disable=SC2086 # a split's three words
	run $s "$@" &
	pids+=("$!")
	if [ "${#pids[@]}" -eq 2 ]; then
		wait "${pids[0]}" "${pids[1]}" || true
		pids=()
	fi
done
for p in "${pids[@]}"; do wait "$p" || true; done

# A JSON number by its key (the files are talkinghead's own, one key a line).
field() { sed -n "s/^ *\"$2\": *\([-0-9.eE+]*\),*$/\1/p" "$work/$1.json" | head -1; }
status=0
printf '%-9s %-10s %-10s %9s %9s %8s\n' split train score mean worst "above .05"
sum=0
for s in "${splits[@]}"; do
	read -r name train score <<<"$s"
	if [ ! -s "$work/$name.json" ]; then
		echo "eval-tracking-splits: split $name failed; see $work/$name.log" >&2
		status=1
		continue
	fi
	mean=$(field "$name" mean_error_iod)
	worst=$(field "$name" max_error_iod)
	above=$(field "$name" 'share_above_0.05')
	printf '%-9s %-10s %-10s %9.5f %9.4f %7.1f%%\n' "$name" "$train" "$score" "$mean" "$worst" \
		"$(awk -v a="$above" 'BEGIN { print 100 * a }')"
	[ "$name" = protocol ] || sum=$(awk -v s="$sum" -v m="$mean" 'BEGIN { print s + m }')
done
[ "$status" -eq 0 ] && printf 'mean of the five development splits: %.5f (the protocol chooses nothing)\n' \
	"$(awk -v s="$sum" 'BEGIN { print s / 5 }')"
echo "eval-tracking-splits: figures in $work"
exit "$status"
