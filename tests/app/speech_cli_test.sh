#!/usr/bin/env bash
# The recogniser adapted to the speaker, end to end on the committed fixture
# corpus (the synthetic talker): adapt-recogniser on takes 1-10, eval phones
# on takes 11-12 with and without it, eval phones and adapt-recogniser on a
# list of recordings, eval live-speech --adapt-recogniser, and the refusals.
th=$1
corpus=$2
. "$(dirname "$0")/common.sh"
for tool in /usr/lib/sphinxtrain/bw /usr/lib/sphinxtrain/map_adapt /usr/bin/sphinx_fe \
	/usr/bin/pocketsphinx_mdef_convert; do
	if [ ! -x "$tool" ]; then
		echo "SKIP: $tool absent (scripts/install-deps.sh installs it)"
		exit 77
	fi
done
per() { python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["phone_error_rate"])' "$1"; }

subset "$tmp/train" s0001 s0002 s0003 s0004 s0005 s0006 s0007 s0008 s0009 s0010
subset "$tmp/test" s0011 s0012

out=$("$th" adapt-recogniser --corpus "$tmp/train" --labels phones.lab --out "$tmp/ear" -q) ||
	fail "adapt-recogniser failed: $out"
echo "$out" | grep -q "adapted the recogniser to 10 takes" || fail "adapt-recogniser said: $out"
for f in mdef means variances mixture_weights transition_matrices feat.params noisedict adaptation.json; do
	[ -s "$tmp/ear/$f" ] || fail "the adapted model has no $f"
done
ls -A "$tmp" | grep -q '\.tmp' && fail "a temporary folder was left behind"
# Again, into "ear/" as a shell completes it: the model is replaced in place.
"$th" adapt-recogniser --corpus "$tmp/train" --labels phones.lab --out "$tmp/ear/" -q >/dev/null ||
	fail "adapt-recogniser into ear/ failed"
[ -s "$tmp/ear/mixture_weights" ] || fail "ear/ holds no model after the second run"
ls -A "$tmp" "$tmp/ear" | grep -q 'tmp-\|sphinxtrain.log' && fail "the second run left files behind"

"$th" eval phones --corpus "$tmp/test" --json "$tmp/base.json" -q >/dev/null || fail "eval phones failed"
"$th" eval phones --corpus "$tmp/test" --acoustic-model "$tmp/ear" --json "$tmp/adapted.json" -q \
	>/dev/null || fail "eval phones --acoustic-model failed"
base=$(per "$tmp/base.json")
adapted=$(per "$tmp/adapted.json")
python3 -c "import sys; sys.exit(0 if $adapted < $base - 0.15 else 1)" ||
	fail "the adapted recogniser is not clearly better on takes it never heard: $adapted against $base"

# Recordings that are not takes: a list of WAVs with their transcripts.
printf '%s\t%s\n' "$tmp/test/takes/s0011/audio.wav" "$(cat "$tmp/test/takes/s0011/transcript.txt")" \
	"$tmp/test/takes/s0012/audio.wav" "$(cat "$tmp/test/takes/s0012/transcript.txt")" >"$tmp/list.tsv"
"$th" eval phones --list "$tmp/list.tsv" --acoustic-model "$tmp/ear" --json "$tmp/list.json" -q \
	>/dev/null || fail "eval phones --list failed"
python3 - "$tmp/list.json" <<'PY' || fail "eval phones --list figures"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["takes"] == 2 and j["skipped"] == [] and j["truth_phones"] > 20, j
assert j["truth"] == "the transcripts, force-aligned", j
PY
printf '%s\t%s\n' "$tmp/train/takes/s0001/audio.wav" "$(cat "$tmp/train/takes/s0001/transcript.txt")" \
	"$tmp/train/takes/s0002/audio.wav" "$(cat "$tmp/train/takes/s0002/transcript.txt")" >"$tmp/voice.tsv"
"$th" adapt-recogniser --list "$tmp/voice.tsv" --out "$tmp/voice-ear" -q >/dev/null ||
	fail "adapt-recogniser --list failed"
[ -s "$tmp/voice-ear/mixture_weights" ] || fail "adapt-recogniser --list made no model"
grep -q '"source": "list ' "$tmp/voice-ear/adaptation.json" || fail "adaptation.json does not name the list"

# Refusals: each names the fault; nothing of the user's is touched.
mkdir -p "$tmp/mine" && echo keep >"$tmp/mine/notes.txt"
expect_error "adapt over a folder of something else" "not an adapted acoustic model" \
	"$th" adapt-recogniser --corpus "$tmp/train" --labels phones.lab --out "$tmp/mine" -q
[ "$(cat "$tmp/mine/notes.txt")" = keep ] || fail "the user's folder was touched"
expect_error "adapt without labels" "aligned.lab" \
	"$th" adapt-recogniser --corpus "$tmp/train" --out "$tmp/ear2" -q
expect_error "adapt from a corpus and a list" "excludes" \
	"$th" adapt-recogniser --corpus "$tmp/train" --list "$tmp/list.tsv" --out "$tmp/ear2"
expect_error "adapt a list with --holdout" "--holdout goes with --corpus" \
	"$th" adapt-recogniser --list "$tmp/list.tsv" --holdout 2 --out "$tmp/ear2"
expect_error "eval phones without input" "--corpus DIR or --list FILE" "$th" eval phones
expect_error "eval phones on a folder that is not a model" "not a pocketsphinx acoustic model" \
	"$th" eval phones --corpus "$tmp/test" --acoustic-model "$tmp/mine" -q
printf '%s\t%s\n' "$tmp/nowhere.wav" "hello there" >"$tmp/bad.tsv"
expect_error "eval phones on a list naming no file" "bad.tsv" "$th" eval phones --list "$tmp/bad.tsv" -q
expect_error "live --acoustic-model without the speech drive" "goes with --drive speech" \
	"$th" live --model "$tmp/ear" --video "take:$tmp/test/takes/s0011" --acoustic-model "$tmp/ear"

# eval live-speech adapts to the codebook's takes itself.
prepare_tracked_corpus "$th" "$corpus"
"$th" eval live-speech --corpus "$tmp/c" --model "$tmp/model" --labels phones.lab --holdout 2 \
	--lags 200 --adapt-recogniser --json "$tmp/ls.json" -q >/dev/null ||
	fail "eval live-speech --adapt-recogniser failed"
python3 - "$tmp/ls.json" <<'PY' || fail "eval live-speech --adapt-recogniser figures"
import json, sys
j = json.load(open(sys.argv[1]))
r = j["recogniser"]
assert r["adapted"] is True and r["adaptation_takes"] >= 8, r
assert len(j["held_out"]) == 2 and j["codebook_takes"] == 10, j
PY
echo "speech_cli: ok"
