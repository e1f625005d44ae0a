#!/usr/bin/env bash
# synth, avatar and render end to end on the committed fixture corpus (trained,
# tracked and made into a codebook here): the 2D video, the avatar (Section 5.1)
# alone and side by side, a tracked take retargeted onto the avatar, and the bad
# inputs, each a clear message and a non-zero exit, never a crash.
# Exits 77 (skipped) when no EGL context can be made on this machine.
th=$1
corpus=$2
. "$(dirname "$0")/common.sh"

prepare_tracked_corpus "$th" "$corpus" codebook
text="Charlie brought his dog out."

# 2D synthesis: the video as long as the audio, the trajectories beside it.
out=$("$th" synth --codebook "$tmp/cb" --model "$tmp/model" --text "$text" --out "$tmp/2d.mp4" \
	--params-out "$tmp/p.csv" --landmarks-out "$tmp/l.csv" 2>&1) || fail "synth failed: $out"
[ -s "$tmp/2d.mp4" ] || fail "synth wrote no MP4"
head -1 "$tmp/p.csv" | grep -q '^frame,time,bs0,' || fail "--params-out header: $(head -1 "$tmp/p.csv")"

# The avatar needs an EGL context; without one every avatar path says so.
if ! av=$("$th" avatar --model "$tmp/model" --out "$tmp/a.glb" 2>&1); then
	fail "avatar failed: $av"
fi
echo "$av" | grep -q "68 constrained" || fail "avatar summary: $av"
out=$("$th" render --model "$tmp/model" --params "$tmp/p.csv" --avatar "$tmp/a.glb" \
	--frames-out "$tmp/r" --avatar-width 160 --avatar-height 120 2>&1)
rc=$?
if [ $rc -ne 0 ] && echo "$out" | grep -qi "egl"; then
	echo "SKIP: no EGL context here: $out"
	exit 77
fi
[ $rc -eq 0 ] || fail "render failed: $out"
frames=$(($(wc -l <"$tmp/p.csv") - 1))
[ "$(ls "$tmp/r" | wc -l)" -eq "$frames" ] || fail "render wrote $(ls "$tmp/r" | wc -l) frames for $frames rows"
head -c 8 "$tmp/r/frame_000000.png" | od -An -c | grep -q 'P   N   G' || fail "render frames are not PNG"

# The avatar beside the 2D frame, with the speech.
out=$("$th" synth --codebook "$tmp/cb" --model "$tmp/model" --text "$text" --avatar default \
	--layout side-by-side --yaw 25 --avatar-width 320 --avatar-height 240 \
	--out "$tmp/side.mp4" 2>&1) || fail "synth --avatar failed: $out"
[ -s "$tmp/side.mp4" ] || fail "synth --avatar wrote no MP4"

# A tracked take retargeted: its own pose drives the avatar's, with its sound.
take=$(ls "$tmp/c/takes" | head -1)
out=$("$th" render --model "$tmp/model" --params "$tmp/c/takes/$take/track.params" \
	--audio "$tmp/c/takes/$take/audio.wav" --avatar-width 160 --avatar-height 120 \
	--out "$tmp/track.mp4" 2>&1) || fail "render of track.params failed: $out"
echo "$out" | grep -q "tracked pose" || fail "track.params did not drive the pose: $out"

# Bad input.
expect_error "avatar to a non-glb" ".glb" "$th" avatar --model "$tmp/model" --out "$tmp/a.obj"
printf 'not a gltf file' >"$tmp/bad.glb"
expect_error "unparsable glTF" "bad.glb" "$th" render --model "$tmp/model" --params "$tmp/p.csv" \
	--avatar "$tmp/bad.glb" --out "$tmp/x.mp4"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >"$tmp/tri.obj"
printf '{"talkinghead": {"version": 1, "face_vertices": [0, 1, 2], "landmark_vertices": [0, 1, 7]}}' \
	>"$tmp/tri.obj.avatar.json"
expect_error "correspondence naming a missing vertex" "tri.obj" "$th" render --model "$tmp/model" \
	--params "$tmp/p.csv" --avatar "$tmp/tri.obj" --out "$tmp/x.mp4"
printf '{"talkinghead": {"version": 1, "face_vertices": [0, 1, 2], "landmark_vertices": [0, 1, 2]}}' \
	>"$tmp/tri.obj.avatar.json"
expect_error "landmark count unlike the model's" "68" "$th" render --model "$tmp/model" \
	--params "$tmp/p.csv" --avatar "$tmp/tri.obj" --out "$tmp/x.mp4"
head -3 "$tmp/p.csv" | sed '1s/bs0/bsX/' >"$tmp/badhdr.csv"
expect_error "params CSV with a foreign header" "badhdr.csv" "$th" render --model "$tmp/model" \
	--params "$tmp/badhdr.csv" --out "$tmp/x.mp4"
expect_error "render without an output" "--out" "$th" render --model "$tmp/model" \
	--params "$tmp/p.csv"
[ ! -e "$tmp/x.mp4" ] || fail "a failed render left $tmp/x.mp4 behind"
expect_error "synth with an empty text" "empty" "$th" synth --codebook "$tmp/cb" \
	--model "$tmp/model" --text " " --out "$tmp/x.mp4"
echo "PASS"
