#!/usr/bin/env bash
# corpus add end to end: H.264 + AAC MP4s made from committed fixture takes
# become takes (a new corpus, then an existing one; --video, a transcript file,
# --list), pass `corpus check`, and `align` gives them the fixture's phones.
# Bad inputs are refused with a message naming the file, and leave nothing.
th=$1
to_mp4=$2
corpus=$3
. "$(dirname "$0")/common.sh"

mkdir -p "$tmp/rec"
for t in s0001 s0002 s0003; do
	"$to_mp4" "$corpus" $t "$tmp/rec/$t.mp4" || fail "could not make an MP4 of $t"
done
"$to_mp4" "$corpus" s0001 "$tmp/rec/silent.mp4" --no-audio || fail "could not make a silent MP4"
said() { cat "$corpus/takes/$1/transcript.txt"; }

# A recording into a folder that does not exist: a new corpus of its format.
"$th" corpus add "$tmp/c" --video "$tmp/rec/s0001.mp4" --transcript "$(said s0001)" >"$tmp/out" 2>&1 ||
	fail "corpus add failed: $(cat "$tmp/out")"
grep -q "take s0001 (a new corpus)" "$tmp/out" || fail "unexpected report: $(cat "$tmp/out")"
grep -q '"width": 360' "$tmp/c/corpus.json" && grep -q '"audio_rate": 22050' "$tmp/c/corpus.json" ||
	fail "the new corpus does not have the recording's format: $(cat "$tmp/c/corpus.json")"
# The transcript from a file, and an id of our own.
said s0002 >"$tmp/rec/s0002.txt"
"$th" corpus add "$tmp/c" --video "$tmp/rec/s0002.mp4" --transcript "$tmp/rec/s0002.txt" --id take-b \
	>"$tmp/out" 2>&1 || fail "corpus add with a transcript file failed: $(cat "$tmp/out")"
grep -q "\"transcript\": \"$(said s0002)\"" "$tmp/c/takes/take-b/take.json" ||
	fail "take-b's transcript is not the file's: $(cat "$tmp/c/takes/take-b/take.json")"
# A list, its paths relative to it.
printf '# recordings\ns0003.mp4\t%s\n' "$(said s0003)" >"$tmp/rec/list.tsv"
"$th" corpus add "$tmp/c" --list "$tmp/rec/list.tsv" >"$tmp/out" 2>&1 || fail "corpus add --list failed: $(cat "$tmp/out")"
grep -q "1 of 1 recordings added" "$tmp/out" || fail "unexpected summary: $(cat "$tmp/out")"
[ -f "$tmp/c/takes/s0002/take.json" ] || fail "the listed recording is not take s0002: $(ls "$tmp/c/takes")"

"$th" corpus check "$tmp/c" >"$tmp/out" 2>&1 || fail "the added takes fail the check: $(cat "$tmp/out")"
grep -q "ok (3 takes)" "$tmp/out" || fail "check: $(cat "$tmp/out")"

# align aligns them: the fixture's phones, in the fixture's audio time.
"$th" align --corpus "$tmp/c" --threads 2 -q >/dev/null 2>"$tmp/out" || fail "align failed: $(cat "$tmp/out")"
for pair in s0001:s0001 take-b:s0002 s0002:s0003; do
	got=$tmp/c/takes/${pair%%:*}/phones.lab
	truth=$corpus/takes/${pair##*:}/phones.lab
	[ -s "$got" ] || fail "align wrote no $got"
	[ "$(awk '$3 != "sil" { print $3 }' "$got")" = "$(awk '$3 != "sil" { print $3 }' "$truth")" ] ||
		fail "$got: the phones differ from the fixture's"
	# The first spoken phone where the fixture's truth has it, within 50 ms.
	start=$(awk '$3 != "sil" { print $1; exit }' "$got")
	truth_start=$(awk '$3 != "sil" { print $1; exit }' "$truth")
	diff=$((start - truth_start))
	[ ${diff#-} -le 500000 ] || fail "$got: the first phone starts at $start, the truth at $truth_start"
done
"$th" corpus check "$tmp/c" >/dev/null || fail "the aligned takes fail the check"
sum=$(cat "$tmp/c/corpus.json" | md5sum)

# Refusals: a message naming the file or take, exit not 0, nothing left behind.
expect_error "an id that exists" "take-b" "$th" corpus add "$tmp/c" --video "$tmp/rec/s0003.mp4" \
	--transcript "x" --id take-b
expect_error "no audio stream" "silent.mp4: no audio stream" "$th" corpus add "$tmp/c" \
	--video "$tmp/rec/silent.mp4" --transcript "x"
echo "not a video" >"$tmp/rec/notes.txt"
expect_error "not a recording" "notes.txt" "$th" corpus add "$tmp/c" --video "$tmp/rec/notes.txt" --transcript x
expect_error "a missing recording" "nothing.mp4" "$th" corpus add "$tmp/c" --video "$tmp/rec/nothing.mp4" --transcript x
expect_error "no transcript" "--transcript" "$th" corpus add "$tmp/c" --video "$tmp/rec/s0003.mp4"
expect_error "--list with --video" "excludes" "$th" corpus add "$tmp/c" --list "$tmp/rec/list.tsv" \
	--video "$tmp/rec/s0003.mp4"
expect_error "a folder that is not a corpus" "not a corpus" "$th" corpus add "$tmp/rec" \
	--video "$tmp/rec/s0003.mp4" --transcript x
printf 's0003.mp4\tfine\nno tab here\n' >"$tmp/rec/bad.tsv"
expect_error "a list line without a tab" "bad.tsv:2" "$th" corpus add "$tmp/c" --list "$tmp/rec/bad.tsv"
printf 's0003.mp4\tfine\nabsent.mp4\tgone\n' >"$tmp/rec/absent.tsv"
expect_error "a list naming a missing file" "absent.tsv:2" "$th" corpus add "$tmp/c" --list "$tmp/rec/absent.tsv"
[ "$(cat "$tmp/c/corpus.json" | md5sum)" = "$sum" ] || fail "a refused add changed corpus.json"
ls -A "$tmp/c/takes" | grep -q partial && fail "a refused add left a partial take"

# A list goes on past a recording that fails, names its line, and exits 1.
printf 'notes.txt\tnot a take\ns0003.mp4\t%s\n' "$(said s0003)" >"$tmp/rec/mixed.tsv"
expect_error "a list with a bad recording" "mixed.tsv:1" "$th" corpus add "$tmp/c" --list "$tmp/rec/mixed.tsv"
echo "$out" | grep -q "1 of 2 recordings added" || fail "mixed list summary: $out"
"$th" corpus check "$tmp/c" | grep -q "ok (4 takes)" || fail "the good line of the mixed list is not a take"
echo "corpus add cli: ok"
