#!/usr/bin/env bash
# A freshly generated fixture corpus passes `corpus check`; corrupting any one
# file of a take makes it fail with a message naming that file; a second
# generation with the same arguments gives byte-identical landmarks, labels and audio.
th=$1
. "$(dirname "$0")/common.sh"

"$th" fixture --out "$tmp/c" --takes 2 --seed 7 -q >/dev/null || fail "fixture generation failed"
"$th" corpus check "$tmp/c" >/dev/null || fail "a fresh corpus does not pass the check"
"$th" fixture --out "$tmp/c" --takes 2 --seed 7 -q >/dev/null 2>&1 && fail "overwrote an existing corpus"

"$th" fixture --out "$tmp/again" --takes 2 --seed 7 -q >/dev/null || fail "second generation failed"
for f in landmarks.csv phones.lab audio.wav frames.csv transcript.txt; do
	cmp -s "$tmp/c/takes/s0001/$f" "$tmp/again/takes/s0001/$f" || fail "$f differs between two generations"
done

take=s0002
expect_fault() { # description, file that must be named; corrupts via the function corrupt_$3
	local what=$1 file=$2 how=$3
	rm -rf "$tmp/x"; cp -a "$tmp/c" "$tmp/x"
	"$how" "$tmp/x/takes/$take"
	out=$("$th" corpus check "$tmp/x" 2>&1)
	local rc=$?
	[ $rc -eq 1 ] || fail "$what: check exited $rc, expected 1: $out"
	echo "$out" | grep -q "$take/$file" || fail "$what: the message does not name $take/$file: $out"
}
truncate_wav() { truncate -s 2000 "$1/audio.wav"; }
drop_landmark_row() { sed -i '$d' "$1/landmarks.csv"; }
drop_frame_row() { sed -i '5d' "$1/frames.csv"; }
garble_take_json() { printf '{"transcript": "x", frame_co' > "$1/take.json"; }
remove_video() { rm "$1/video.avi"; }
label_past_audio() { echo "999000000 999100000 sil" >> "$1/phones.lab"; }
truncate_video() { truncate -s 30000 "$1/video.avi"; }

expect_fault "truncated WAV" audio.wav truncate_wav
expect_fault "dropped landmark row" landmarks.csv drop_landmark_row
expect_fault "dropped frames.csv row" frames.csv drop_frame_row
expect_fault "garbled take.json" take.json garble_take_json
expect_fault "missing video" video.avi remove_video
expect_fault "label past the audio" phones.lab label_past_audio
expect_fault "truncated video" video.avi truncate_video
echo "corpus check: ok"
