#!/usr/bin/env bash
# codebook / similarity end to end on the committed fixture corpus (trained and
# tracked here), an incremental --add-to, and the bad inputs: each a clear
# message and a non-zero exit, never a crash.
th=$1
corpus=$2
. "$(dirname "$0")/common.sh"

prepare_tracked_corpus "$th" "$corpus"
takes=$(ls "$tmp/c/takes" | wc -l)

# A full build.
out=$("$th" codebook --corpus "$tmp/c" --model "$tmp/model" --out "$tmp/full.cb") ||
	fail "codebook failed: $out"
echo "$out" | grep -q "$takes takes ($takes added" || fail "codebook did not take every take: $out"
[ -s "$tmp/full.cb" ] || fail "no codebook written"

# Table 1 lines: a phone, then three phones each with a score in (0, 1].
table=$("$th" similarity --codebook "$tmp/full.cb" --phones m,f,t --png "$tmp/s.png") ||
	fail "similarity failed: $table"
[ "$(echo "$table" | wc -l)" -eq 3 ] || fail "similarity printed $(echo "$table" | wc -l) lines for 3 phones"
echo "$table" | awk '{ if (NF != 7) exit 1; for (i = 3; i <= 7; i += 2) if ($i <= 0 || $i > 1) exit 1 }' ||
	fail "similarity lines are not 'phone  p s  p s  p s': $table"
echo "$table" | awk '{ if ($3 < $5 || $5 < $7) exit 1 }' || fail "scores are not in rank order: $table"
echo "$table" | head -1 | grep -q '^m  ' || fail "first line is not m's: $table"
head -c 8 "$tmp/s.png" | od -An -c | grep -q 'P   N   G' || fail "--png did not write a PNG"
all=$("$th" similarity --codebook "$tmp/full.cb" --top 1) || fail "similarity --top 1 failed"
echo "$all" | awk 'NF != 3 && !/not observed/ { exit 1 }' || fail "--top 1 lines: $all"

# Incremental: a codebook of the first takes, extended by the rest, equals the full build.
mkdir -p "$tmp/hide"
half=$(ls "$tmp/c/takes" | tail -n +7)
for t in $half; do mv "$tmp/c/takes/$t/track.params" "$tmp/hide/$t.params"; done
out=$("$th" codebook --corpus "$tmp/c" --model "$tmp/model" --out "$tmp/part.cb" 2>&1) ||
	fail "partial codebook failed: $out"
echo "$out" | grep -q "without track.params" || fail "no skip count: $out"
echo "$out" | grep -q "6 added" || fail "partial build did not add 6 takes: $out"
for t in $half; do mv "$tmp/hide/$t.params" "$tmp/c/takes/$t/track.params"; done
out=$("$th" codebook --corpus "$tmp/c" --model "$tmp/model" --add-to "$tmp/part.cb" --out "$tmp/grown.cb") ||
	fail "--add-to failed: $out"
echo "$out" | grep -q "6 already present" || fail "--add-to did not keep the old takes: $out"
cmp -s <("$th" similarity --codebook "$tmp/full.cb") <("$th" similarity --codebook "$tmp/grown.cb") ||
	fail "the extended codebook's matrix differs from the full build's"

# Options recompute the matrix from the stored observations.
a=$("$th" similarity --codebook "$tmp/full.cb" --phones m)
b=$("$th" similarity --codebook "$tmp/full.cb" --phones m --gamma 50)
[ "$a" != "$b" ] || fail "--gamma changed nothing"
expect_error "unknown option value" "total-area" "$th" similarity --codebook "$tmp/full.cb" --variability bogus
expect_error "unknown phone" "xx" "$th" similarity --codebook "$tmp/full.cb" --phones m,xx

# Bad inputs.
head -c 2000 "$tmp/full.cb" > "$tmp/truncated.cb"
expect_error "truncated codebook" "truncated.cb" "$th" similarity --codebook "$tmp/truncated.cb"
expect_error "a model as a codebook" "model" "$th" similarity --codebook "$tmp/model"
expect_error "missing codebook" "nosuch.cb" "$th" similarity --codebook "$tmp/nosuch.cb"
take=$(ls "$tmp/c/takes" | head -1)
"$th" train --corpus "$tmp/c" --count 10 --out "$tmp/other.model" >/dev/null || fail "second train failed"
expect_error "trajectories of another model" "track.params" "$th" codebook --corpus "$tmp/c" --model "$tmp/other.model" --out "$tmp/x.cb"
expect_error "--add-to with another model" "part.cb" "$th" codebook --corpus "$tmp/c" --model "$tmp/other.model" --add-to "$tmp/part.cb" --out "$tmp/x.cb"
echo "0 100000000000 aa" > "$tmp/c/takes/$take/phones.lab"
expect_error "labels past the video" "$take/phones.lab" "$th" codebook --corpus "$tmp/c" --model "$tmp/model" --out "$tmp/x.cb"
[ ! -e "$tmp/x.cb" ] || fail "a failed build left a codebook"

# An output is never one of the inputs, under any name: each is refused before
# anything is read or written, and the input stays as it was.
sum() { md5sum "$1" | cut -d' ' -f1; }
model_sum=$(sum "$tmp/model")
cb_sum=$(sum "$tmp/full.cb")
ln -s "$tmp/model" "$tmp/model-link"
expect_error "codebook --out the model" "is also an input" "$th" codebook --corpus "$tmp/c" --model "$tmp/model" --out "$tmp/model"
expect_error "codebook --out the model by another name" "is also an input" "$th" codebook --corpus "$tmp/c" --model "$tmp/model" --out "$tmp/model-link"
expect_error "similarity --png the codebook" "is also an input" "$th" similarity --codebook "$tmp/full.cb" --png "$tmp/full.cb"
expect_error "avatar --out the model" "is also an input" "$th" avatar --model "$tmp/model" --out "$tmp/model"
expect_error "track --out the video" "is also an input" "$th" track --model "$tmp/model" --video "$tmp/c/takes/$take/video.avi" --out "$tmp/c/takes/$take/video.avi"
expect_error "track --params-out the model" "is also an input" "$th" track --model "$tmp/model" --video "$tmp/c/takes/$take/video.avi" --out "$tmp/t.csv" --params-out "$tmp/model"
expect_error "track with two outputs the same" "is also an input" "$th" track --model "$tmp/model" --video "$tmp/c/takes/$take/video.avi" --out "$tmp/t.csv" --sheet "$tmp/t.csv"
expect_error "synth --params-out the codebook" "is also an input" "$th" synth --codebook "$tmp/full.cb" --model "$tmp/model" --text "hello" --out "$tmp/s.mp4" --params-out "$tmp/full.cb"
[ "$(sum "$tmp/model")" = "$model_sum" ] || fail "a refused command changed the model"
[ "$(sum "$tmp/full.cb")" = "$cb_sum" ] || fail "a refused command changed the codebook"
[ -L "$tmp/model-link" ] || fail "the link to the model was replaced"
[ ! -e "$tmp/t.csv" ] || fail "a refused track wrote an output"
# align never writes labels over a take's own files, --force or not.
audio_sum=$(sum "$tmp/c/takes/$take/audio.wav")
expect_error "align --labels audio.wav" "a take's own file" "$th" align --corpus "$tmp/c" --labels audio.wav --force
[ "$(sum "$tmp/c/takes/$take/audio.wav")" = "$audio_sum" ] || fail "align replaced a take's audio"
echo "codebook cli: ok"
