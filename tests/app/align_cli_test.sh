#!/usr/bin/env bash
# align and eval align end to end on four committed fixture takes: labels
# written atomically beside the take, ground truth never overwritten without
# --force, the same labels every run, accuracy against the truth, and clear
# messages naming the take for bad inputs.
th=$1
corpus=$2
. "$(dirname "$0")/common.sh"

subset "$tmp/c" s0001 s0002 s0003 s0004
sum_before=$(cat "$tmp"/c/takes/*/phones.lab | md5sum)

# Ground truth is there: refused, nothing touched, and the message says why.
expect_error "align over existing phones.lab" "--force" "$th" align --corpus "$tmp/c" -q
[ "$(cat "$tmp"/c/takes/*/phones.lab | md5sum)" = "$sum_before" ] || fail "phones.lab changed without --force"

"$th" align --corpus "$tmp/c" --labels aligned.lab --threads 2 -q >/dev/null || fail "align --labels failed"
for t in "$tmp"/c/takes/*/; do
	[ -s "$t/aligned.lab" ] || fail "no aligned.lab in $t"
	head -1 "$t/aligned.lab" | grep -qE '^0 [0-9]+ [a-z]+$' || fail "$t/aligned.lab does not start at 0"
	# The same phones as the truth (pauses aside).
	[ "$(awk '$3 != "sil" { print $3 }' "$t/aligned.lab")" = "$(awk '$3 != "sil" { print $3 }' "$t/phones.lab")" ] ||
		fail "$t: aligned phones differ from the truth"
	# espeak-ng's labels end at the nearest 100 ns, the aligner's round up.
	end=$(tail -1 "$t/aligned.lab" | cut -d' ' -f2)
	truth_end=$(tail -1 "$t/phones.lab" | cut -d' ' -f2)
	[ $((end - truth_end)) -ge 0 ] && [ $((end - truth_end)) -le 1 ] ||
		fail "$t: the labels end at $end, the audio at $truth_end"
done
ls -A "$tmp"/c/takes/*/ | grep -q '\.tmp' && fail "a temporary file was left behind"
expect_error "align over existing aligned.lab" "aligned.lab" "$th" align --corpus "$tmp/c" --labels aligned.lab -q
first=$(cat "$tmp"/c/takes/*/aligned.lab | md5sum)
"$th" align --corpus "$tmp/c" --labels aligned.lab --force --threads 1 -q >/dev/null || fail "align --force failed"
[ "$(cat "$tmp"/c/takes/*/aligned.lab | md5sum)" = "$first" ] || fail "a second run (one thread) gave other labels"
expect_error "a path for --labels" "file name" "$th" align --corpus "$tmp/c" --labels ../x.lab

# The aligner's labels pass the corpus check in place of the truth.
"$th" align --corpus "$tmp/c" --force -q >/dev/null || fail "align --force over phones.lab failed"
"$th" corpus check "$tmp/c" >/dev/null || fail "aligned phones.lab broke the corpus check"

# eval align against the untouched truth.
subset "$tmp/e" s0001 s0002 s0003 s0004
"$th" eval align --help >/dev/null 2>&1 || fail "eval align is not a command (addEvalAlignCommand not wired into eval)"
"$th" eval align --corpus "$tmp/e" --json "$tmp/eval.json" -q > "$tmp/eval.txt" || fail "eval align failed"
grep -q "4 of 4 takes aligned" "$tmp/eval.txt" || fail "eval align summary: $(cat "$tmp/eval.txt")"
python3 - "$tmp/eval.json" <<'PY' || fail "eval align figures out of bounds: $(cat "$tmp/eval.json")"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["takes_aligned"] == 4 and j["takes_same_phones"] == 4, j
assert j["boundaries"] > 60, j
# Measured 16.5 ms and 93% on these takes; 14.2 ms and 95% on all 12 committed takes.
assert j["mean_ms"] < 30 and j["within_50ms"] >= 0.8, j
assert j["pause_penalty_nats"] == 100, j
assert 0 <= j["within_20ms"] <= j["within_50ms"] <= 1, j
for key in ("median_ms", "bias_ms", "by_class", "per_take"):
    assert key in j, key
PY

# Bad inputs: each a message naming the take (and file), never a crash.
expect_error "pause penalty out of range" "--pause-penalty" "$th" align --corpus "$tmp/e" \
	--labels y.lab --pause-penalty 150
expect_error "missing corpus" "/nonexistent/corpus" "$th" align --corpus /nonexistent/corpus
subset "$tmp/b" s0001 s0002
rm "$tmp/b/takes/s0001/transcript.txt"
expect_error "missing transcript" "s0001/transcript.txt" "$th" align --corpus "$tmp/b" --labels x.lab -q
[ -s "$tmp/b/takes/s0002/x.lab" ] || fail "one bad take stopped the others from being aligned"
printf ' .,\n' > "$tmp/b/takes/s0001/transcript.txt"
expect_error "empty transcript" "take s0001" "$th" align --corpus "$tmp/b" --labels y.lab -q
rm "$tmp/b/takes/s0001/audio.wav"
expect_error "missing audio" "s0001/audio.wav" "$th" align --corpus "$tmp/b" --labels z.lab -q
echo "hello" > "$tmp/b/takes/s0002/transcript.txt"
printf 'RIFF' > "$tmp/b/takes/s0001/audio.wav"
expect_error "corrupt audio" "s0001/audio.wav" "$th" align --corpus "$tmp/b" --labels w.lab -q
echo "align cli: ok"
