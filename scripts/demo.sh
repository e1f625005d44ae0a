#!/usr/bin/env bash
# The main job on the bundled fixture: installs what is missing, builds, then runs
# the paper's pipeline on a synthetic talking-face corpus in out/:
#   fixture (corpus with audio and transcripts) -> corpus check -> train the face
#   model on 30 frames -> track and encode every take -> align the audio to phones
#   -> build the codebook and similarity matrix -> synthesise the paper's test
#   sentence as out/charlie.mp4 (H.264 + AAC) with its parameters and landmarks
#   -> make the default avatar for the model (out/avatar.glb) -> the avatar says
#   the sentence beside the 2D face, turning its head +/-25 degrees
#   (out/charlie-avatar.mp4, Section 5.1).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"$top/scripts/install-deps.sh"
# The demo runs the command line only: the tests and benchmarks are not built.
TH_BUILD_TARGETS=talkinghead "$top/scripts/build.sh" "$top/build"
th="$top/build/app/talkinghead"
out="$top/out"
takes=${TH_DEMO_TAKES:-60}
mkdir -p "$out"
rm -rf "$out/fixture"
"$th" fixture --out "$out/fixture" --takes "$takes" --seed 1 --contact-sheet "$out/fixture-sheet.png"
"$th" corpus check "$out/fixture"
"$th" corpus info "$out/fixture"
"$th" train --corpus "$out/fixture" --count 30 --out "$out/face.model"
"$th" track --corpus "$out/fixture" --model "$out/face.model" -q
# The fixture's phones.lab is ground truth; the aligner's labels go beside it.
"$th" align --corpus "$out/fixture" --labels aligned.lab --force -q
"$th" codebook --corpus "$out/fixture" --model "$out/face.model" --labels aligned.lab \
	--out "$out/fixture.codebook"
"$th" similarity --codebook "$out/fixture.codebook" --png "$out/similarity.png" \
	--phones p,b,m,f,v,t,ch
"$th" synth --codebook "$out/fixture.codebook" --model "$out/face.model" \
	--text "Charlie brought his dog out but their only pure intent was to catch churchgoers wearing turquoise." \
	--out "$out/charlie.mp4" --params-out "$out/charlie-params.csv" \
	--landmarks-out "$out/charlie-landmarks.csv"
"$th" avatar --model "$out/face.model" --out "$out/avatar.glb"
"$th" synth --codebook "$out/fixture.codebook" --model "$out/face.model" \
	--text "Charlie brought his dog out but their only pure intent was to catch churchgoers wearing turquoise." \
	--avatar "$out/avatar.glb" --layout side-by-side --yaw 25 --out "$out/charlie-avatar.mp4"
echo "demo: wrote $out/charlie.mp4 and $out/charlie-avatar.mp4"
