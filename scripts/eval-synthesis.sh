#!/usr/bin/env bash
# The synthesis evaluation of docs/evaluation.md: a 200-take fixture corpus,
# tracked and aligned by the project's own tools (not from ground truth), then
# the aligner against the fixture's labels, the codebook and its similarity
# matrix (Table 1), and eval synth with 20 takes held out.
#   scripts/eval-synthesis.sh [WORKDIR]      (default out/eval-synthesis)
# Extra fixture arguments (e.g. --blink-rate 16) come from TH_FIXTURE_ARGS.
# Needs a build in build/ (scripts/build.sh); about two minutes on 2 cores.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
th=${TH_BIN:-$top/build/app/talkinghead}
work=${1:-$top/out/eval-synthesis}
# Only a folder this script made (or an empty or missing one) is replaced.
if [ -e "$work" ] && [ -n "$(ls -A "$work")" ] && [ ! -f "$work/.eval-synthesis" ]; then
	echo "eval-synthesis: $work exists and was not made by this script; not replaced" >&2
	exit 2
fi
rm -rf "$work"
mkdir -p "$work"
touch "$work/.eval-synthesis"
corpus="$work/corpus"
# shellcheck disable=SC2086 # TH_FIXTURE_ARGS is a list of arguments
"$th" fixture --out "$corpus" --takes 200 --seed 7 -q ${TH_FIXTURE_ARGS:-}
"$th" train --corpus "$corpus" --count 30 --out "$work/face.model"
"$th" track --corpus "$corpus" --model "$work/face.model" -q
"$th" align --corpus "$corpus" --labels aligned.lab -q
"$th" eval align --corpus "$corpus" --json "$work/align.json" -q
"$th" codebook --corpus "$corpus" --model "$work/face.model" --labels aligned.lab \
	--out "$work/face.codebook"
"$th" similarity --codebook "$work/face.codebook" --png "$work/similarity.png" \
	--phones p,b,m,f,v,t,ch
"$th" eval synth --corpus "$corpus" --model "$work/face.model" --holdout 20 \
	--labels aligned.lab --json "$work/synth.json" --plot "$work/figure1.png"
echo "eval-synthesis: figures in $work/align.json and $work/synth.json"
