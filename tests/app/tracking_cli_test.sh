#!/usr/bin/env bash
# train / track / label end to end on the committed fixture corpus, and the bad
# inputs a user gives them: each a clear message and a non-zero exit, or low-confidence
# frames, never a crash.
th=$1
corpus=$2
. "$(dirname "$0")/common.sh"

cp -a "$corpus" "$tmp/c"
"$th" train --corpus "$tmp/c" --count 12 --out "$tmp/model" >/dev/null || fail "train --corpus failed"
take=$(ls "$tmp/c/takes" | head -1)
"$th" track --model "$tmp/model" --video "take:$tmp/c/$take" --out "$tmp/track.csv" \
	--params-out "$tmp/track.params" >/dev/null || fail "track --video failed"
head -1 "$tmp/track.csv" | grep -q ',confidence$' || fail "track.csv has no confidence column"
rows=$(($(wc -l < "$tmp/track.csv") - 1))
frames=$(($(wc -l < "$tmp/c/takes/$take/frames.csv") - 1))
[ "$rows" -eq "$frames" ] || fail "track.csv has $rows rows for $frames frames"
"$th" track --model "$tmp/model" --corpus "$tmp/c" -q >/dev/null || fail "track --corpus failed"
for t in "$tmp"/c/takes/*/; do
	[ -s "$t/track.csv" ] && [ -s "$t/track.params" ] || fail "track --corpus left no output in $t"
done
"$th" corpus check "$tmp/c" >/dev/null || fail "tracking output broke the corpus check"

# Training from image and .pts pairs, with a file of a different point count.
mkdir -p "$tmp/img"
"$th" label --video "take:$tmp/c/$take" --count 4 --out "$tmp/img" --no-proposals >/dev/null ||
	fail "label --no-proposals failed"
[ "$(ls "$tmp"/img/*.png | wc -l)" -eq 5 ] || fail "label wrote $(ls "$tmp"/img/*.png | wc -l) PNGs, expected 4 frames and a contact sheet"
i=0
for png in "$tmp"/img/frame_*.png; do
	stem=$(basename "$png" .png)
	n=68; [ $i -eq 2 ] && n=67
	{ echo "version: 1"; echo "n_points: $n"; echo "{"; for k in $(seq 1 $n); do echo "$((100 + k)) $((80 + k % 17))"; done; echo "}"; } > "$tmp/img/$stem.pts"
	i=$((i + 1))
done
expect_error "pts files with differing counts" ".pts" "$th" train --images "$tmp/img" --landmarks "$tmp/img" --out "$tmp/m2"

# Bad models and videos.
head -c 1000 "$tmp/model" > "$tmp/truncated.model"
expect_error "truncated model" "truncated.model" "$th" track --model "$tmp/truncated.model" --video "take:$tmp/c/$take" --out "$tmp/x.csv"
cp "$tmp/c/takes/$take/audio.wav" "$tmp/foreign.model"
expect_error "model from another program" "foreign.model" "$th" track --model "$tmp/foreign.model" --video "take:$tmp/c/$take" --out "$tmp/x.csv"
expect_error "missing model" "nosuch.model" "$th" track --model "$tmp/nosuch.model" --video "take:$tmp/c/$take" --out "$tmp/x.csv"
echo "not a video" > "$tmp/bad.avi"
expect_error "a predictor restart on a model without the mapping" "--predictor-mapping" "$th" track --model "$tmp/model" \
	--video "take:$tmp/c/$take" --out "$tmp/x.csv" --predictor-restart
expect_error "an unknown fitting algorithm" "alternating" "$th" track --model "$tmp/model" \
	--video "take:$tmp/c/$take" --out "$tmp/x.csv" --algorithm simultaneous
expect_error "an algorithm for a whole corpus" "go with --video" "$th" track --model "$tmp/model" \
	--corpus "$tmp/c" --algorithm alternating
[ ! -e "$tmp/x.csv" ] || fail "track wrote landmarks after refusing its options"
# With the mapping, the tracker restarts from dlib's predictor as well, when the
# predictor is installed (Debian's libdlib-data).
if [ -f /usr/share/dlib/shape_predictor_68_face_landmarks.dat ]; then
	"$th" train --corpus "$tmp/c" --count 12 --predictor-mapping --out "$tmp/mapped.model" |
		grep -q "predictor mapping learned" || fail "train --predictor-mapping learned no mapping"
	"$th" track --model "$tmp/mapped.model" --video "take:$tmp/c/$take" --out "$tmp/mapped.csv" \
		--predictor-restart --algorithm alternating >/dev/null || fail "track --predictor-restart failed"
	[ "$(wc -l <"$tmp/mapped.csv")" = "$(wc -l <"$tmp/track.csv")" ] ||
		fail "track --predictor-restart tracked another number of frames"
fi
expect_error "unreadable video" "bad.avi" "$th" track --model "$tmp/model" --video "$tmp/bad.avi" --out "$tmp/x.csv"

# Labelling where the model is weakest needs a track with confidence; extra
# training folders must exist.
expect_error "a track without confidence" "no confidence column" "$th" label --video "take:$tmp/c/$take" \
	--from-track "$tmp/c/takes/$take/landmarks.csv" --count 3 --no-proposals --out "$tmp/weak"
[ ! -e "$tmp/weak/frame_000000.png" ] || fail "label wrote frames for a track it refused"
expect_error "a missing --add folder" "/nonexistent/labels" "$th" train --corpus "$tmp/c" --count 12 \
	--add /nonexistent/labels --out "$tmp/added.model"
[ ! -e "$tmp/added.model" ] || fail "train wrote a model after refusing --add"

# eval track with the synthetic protocol's split: the figures, and the
# splits it refuses.
"$th" eval track --corpus "$tmp/c" --train-takes 1-10 --train-at 0.25,0.75 --score-takes 11-12 \
	--json "$tmp/split.json" 2>"$tmp/split.err" || fail "eval track --train-takes failed"
grep -q "worst point" "$tmp/split.err" || fail "eval track does not name its worst point"
python3 - "$tmp/split.json" <<'PY' || fail "eval track --train-takes wrote the wrong figures"
import json, sys
j = json.load(open(sys.argv[1]))
assert len(j["training_frames"]) == 20, j["training_frames"]
assert sorted(j["held_out"]) == ["s0011", "s0012"], j["held_out"]
assert j["max_point_error_px"] >= j["max_frame_error_px"] > 0
assert j["worst_point"]["take"] in ("s0011", "s0012")
assert 0 <= j["shape_reach_mean_px"] <= j["shape_reach_max_point_px"]
PY
expect_error "overlapping takes" "both trained on and scored" "$th" eval track --corpus "$tmp/c" \
	--train-takes 1-11 --score-takes 11-12
expect_error "takes past the end" "not within the corpus's 12 takes" "$th" eval track \
	--corpus "$tmp/c" --score-takes 11-13
expect_error "takes counted from 0" "counts takes from 1" "$th" eval track --corpus "$tmp/c" \
	--score-takes 0-2
expect_error "a fraction past the take" "[0, 1)" "$th" eval track --corpus "$tmp/c" \
	--train-takes 1-10 --train-at 0.5,1 --score-takes 11-12

# A video with no face: every frame tracked, all with low confidence.
mkdir -p "$tmp/blank"
python3 - "$tmp/blank" <<'PY' || fail "could not write blank frames"
import sys, zlib, struct
w, h = 360, 288
raw = b"".join(b"\x00" + bytes([90, 90, 90]) * w for _ in range(h))
def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
for i in range(5):
    open(f"{sys.argv[1]}/blank_{i:03d}.png", "wb").write(png)
PY
"$th" track --model "$tmp/model" --video "file:$tmp/blank" --out "$tmp/blank.csv" >/dev/null 2>&1 || fail "tracking a faceless video failed"
awk -F, 'NR > 1 && $NF >= 0.3 { bad = 1 } END { exit bad }' "$tmp/blank.csv" || fail "a faceless frame got a high confidence"
echo "tracking cli: ok"
