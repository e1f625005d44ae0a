#!/usr/bin/env bash
# The commands against careless or hostile input: sizes nothing
# else bounds, files that claim too much, inputs that would block, outputs
# that would destroy, typographic text. Each bad case is a clear message and a
# non-zero exit, never a crash, a hang or damage; each ordinary one works.
th=$1
corpus=$2
. "$(dirname "$0")/common.sh"

prepare_tracked_corpus "$th" "$corpus" codebook
synth=("$th" synth --codebook "$tmp/cb" --model "$tmp/model")
take=$tmp/c/takes/s0001

# --- Sizes: bounded with a clear error before anything is allocated.
expect_error "a negative width" "--width" "${synth[@]}" --text hello --width -5 --out "$tmp/o.mp4"
expect_error "a huge height" "--height" "${synth[@]}" --text hello --height 100000 --out "$tmp/o.mp4"
expect_error "a million fps" "--fps" "${synth[@]}" --text hello --fps 1e6 --params-out "$tmp/p.csv"
printf '0 9223372036854775807 sil\n' >"$tmp/big.lab"
expect_error "a label ending at 2^63" "more than 24 hours" "${synth[@]}" --phones "$tmp/big.lab" \
	--params-out "$tmp/p.csv"
printf '0 100000 sil\n100000 99999999999999 aa\n' >"$tmp/long.lab"
expect_error "a label of three years" "more than 24 hours" "${synth[@]}" --phones "$tmp/long.lab" \
	--params-out "$tmp/p.csv"
# A PNG header claiming 100000 x 100000 pixels (a few bytes of file).
printf '\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR\x00\x01\x86\xa0\x00\x01\x86\xa0\x08\x02\x00\x00\x00\x00\x00\x00\x00' \
	>"$tmp/huge.png"
expect_error "a background claiming 10^10 pixels" "claims 100000x100000" "${synth[@]}" \
	--text hello --background "$tmp/huge.png" --out "$tmp/o.mp4"
[ ! -e "$tmp/o.mp4" ] || fail "a refused synth left an output"

# Training on landmarks no image has: refused by the reader, naming the file.
mkdir -p "$tmp/img" "$tmp/lm"
python3 - "$tmp" <<'PY' || fail "could not write the training images"
import struct, sys, zlib
tmp = sys.argv[1]
def png(w, h):
    raw = b''.join(b'\0' + bytes((x * 7 + y * 3) % 256 for x in range(w * 3)) for y in range(h))
    c = lambda t, d: struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
    return b'\x89PNG\r\n\x1a\n' + c(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0)) + c(b'IDAT', zlib.compress(raw)) + c(b'IEND', b'')
for i in range(3):
    open(f'{tmp}/img/f{i}.png', 'wb').write(png(64, 64))
    pts = [(10 + i, 10), (50, 12 + i), (30, 50), (1e308 if i == 1 else 20, 30)]
    open(f'{tmp}/lm/f{i}.pts', 'w').write('version: 1\nn_points: 4\n{\n' + ''.join(f'{x} {y}\n' for x, y in pts) + '}\n')
PY
expect_error "a landmark at 1e308" "f1.pts:7: the point" "$th" train --images "$tmp/img" \
	--landmarks "$tmp/lm" --out "$tmp/m.model" --no-detector
cp "$tmp/img/f0.png" "$tmp/f0.keep"
expect_error "train --out a training image" "is also an input" "$th" train --images "$tmp/img" \
	--landmarks "$tmp/lm" --out "$tmp/img/f0.png" --no-detector
cmp -s "$tmp/img/f0.png" "$tmp/f0.keep" || fail "train --out replaced a training image"

# --- Inputs that would block: refused at once.
mkfifo "$tmp/fifo.avi" "$tmp/fifo.png"
expect_error "track --video a FIFO" "FIFO" timeout 20 "$th" track --model "$tmp/model" \
	--video "$tmp/fifo.avi" --out "$tmp/t.csv"
expect_error "a background that is a FIFO" "FIFO" timeout 20 "${synth[@]}" --text hello \
	--background "$tmp/fifo.png" --out "$tmp/o.mp4"

# --- Outputs: committed together, only when the command succeeds.
echo "keep me" >"$tmp/keep.csv"
echo "not an avatar" >"$tmp/bad.glb"
expect_error "synth with a bad avatar" "bad.glb" "${synth[@]}" --text hello \
	--params-out "$tmp/keep.csv" --out "$tmp/keep.mp4" --avatar "$tmp/bad.glb"
[ "$(cat "$tmp/keep.csv")" = "keep me" ] || fail "a failed synth replaced --params-out"
[ ! -e "$tmp/keep.mp4" ] || fail "a failed synth left --out"
ls -a "$tmp" | grep -q '\.stage-' && fail "a failed synth left a staged output: $(ls -a "$tmp")"
cp "$tmp/big.lab" "$tmp/big.keep"
expect_error "--phones-out the --phones input" "is also an input" "${synth[@]}" \
	--phones "$tmp/big.lab" --phones-out "$tmp/big.lab"
cmp -s "$tmp/big.lab" "$tmp/big.keep" || fail "synth --phones-out replaced its input"
# A frames folder is replaced whole: no stale frame of a longer run survives.
"${synth[@]}" --text "Charlie brought his dog out." --frames-out "$tmp/fr" --width 64 --height 48 -q ||
	fail "synth --frames-out failed"
long=$(ls "$tmp/fr" | wc -l)
"${synth[@]}" --text "hi" --frames-out "$tmp/fr" --width 64 --height 48 -q ||
	fail "synth --frames-out again failed"
short=$(ls "$tmp/fr" | wc -l)
[ "$short" -lt "$long" ] || fail "the second run left $short frames (the first wrote $long)"
"${synth[@]}" --text "hi" --params-out "$tmp/hi.csv" -q || fail "synth --params-out failed"
[ "$short" -eq $(($(wc -l <"$tmp/hi.csv") - 1)) ] || fail "$short frames for $(($(wc -l <"$tmp/hi.csv") - 1)) rows"
echo "mine" >"$tmp/fr/notes.txt"
expect_error "a frames folder holding other files" "notes.txt" "${synth[@]}" --text hi \
	--frames-out "$tmp/fr" --width 64 --height 48
[ "$(cat "$tmp/fr/notes.txt")" = "mine" ] || fail "a refused synth touched the user's file"

# A fixture that fails at its last output (a contact sheet in a missing
# folder) leaves no half corpus behind.
expect_error "fixture with a sheet nowhere" "$tmp/nowhere/sheet.png" "$th" fixture --takes 1 \
	--out "$tmp/fx" --contact-sheet "$tmp/nowhere/sheet.png" -q
[ ! -e "$tmp/fx" ] || fail "a failed fixture left a corpus: $(ls -a "$tmp/fx")"
ls -a "$tmp" | grep -q '\.stage-' && fail "a failed fixture left a staged output: $(ls -a "$tmp")"

# A rerun of label never replaces a corrected .pts; it removes only its own
# untouched proposals; a folder of another video's frames is refused.
"$th" label --video "take:$tmp/c/s0001" --count 5 --out "$tmp/lab" >/dev/null || fail "label failed"
[ "$(ls "$tmp/lab"/*.pts | wc -l)" -eq 5 ] || fail "label proposed $(ls "$tmp/lab" | tr '\n' ' ')"
mine=$(ls "$tmp/lab"/*.pts | head -1)
sed -i '4s/^/1/' "$mine" && cp "$mine" "$tmp/mine.pts"
echo "mine" >"$tmp/lab/notes.txt"
out=$("$th" label --video "take:$tmp/c/s0001" --count 3 --out "$tmp/lab" 2>&1) || fail "label rerun failed: $out"
cmp -s "$mine" "$tmp/mine.pts" || fail "label replaced a corrected .pts"
echo "$out" | grep -qF "kept $(basename "$mine")" || fail "label did not say it kept $(basename "$mine"): $out"
[ "$(ls "$tmp/lab"/*.pts | wc -l)" -le 4 ] || fail "label left untouched proposals: $(ls "$tmp/lab" | tr '\n' ' ')"
[ "$(cat "$tmp/lab/notes.txt")" = "mine" ] || fail "label touched the user's notes"
before=$(cd "$tmp/lab" && md5sum ./*)
expect_error "label into another video's folder" "labels another video" "$th" label \
	--video "take:$tmp/c/s0007" --count 3 --out "$tmp/lab"
[ "$(cd "$tmp/lab" && md5sum ./*)" = "$before" ] || fail "a refused label changed the folder"

# --- Text as people type it.
"${synth[@]}" --text "Don’t say “hello,world” — ok" --params-out "$tmp/t.csv" -q ||
	fail "synth refused typographic punctuation"

# --- A video with a frame that does not decode: the frames after it keep
# their numbers (and so their times against the audio).
python3 - "$take/video.avi" "$tmp/bad.avi" <<'PY' || fail "could not spoil the video"
import sys
d = bytearray(open(sys.argv[1], 'rb').read())
at = d.find(b'movi')
for k in range(10):
    at = d.find(b'00dc', at + 4)
size = int.from_bytes(d[at + 4:at + 8], 'little')
d[at + 8:at + 8 + size] = bytes(size)  # frame 9
open(sys.argv[2], 'wb').write(d)
PY
"$th" track --model "$tmp/model" --video "$tmp/bad.avi" --out "$tmp/bad.csv" -q 2>/dev/null ||
	fail "track --video on a damaged video failed"
frames=$(cut -d, -f1 "$tmp/bad.csv" | tail -n +2 | tr '\n' ' ')
echo "$frames" | grep -q ' 8 10 ' || fail "frame 9 should be missing, not renumbered: $frames"
[ "$(tail -1 "$tmp/bad.csv" | cut -d, -f1)" = 41 ] || fail "the last frame is not 41: $frames"

# --- corpus check reads every file of a take.
check_fault() { # description, file to spoil (a command on it), text of the fault
	local what=$1 needle=$3
	rm -rf "$tmp/cc" && cp -a "$tmp/c" "$tmp/cc"
	(cd "$tmp/cc/takes/s0001" && eval "$2") || fail "$what: could not spoil the take"
	expect_error "corpus check: $what" "$needle" "$th" corpus check "$tmp/cc"
}
"$th" corpus check "$tmp/c" >/dev/null || fail "corpus check of the tracked corpus failed"
check_fault "a truncated track.params" "head -c 100 track.params >x && mv x track.params" "track.params: checksum"
check_fault "a garbage track.params" "head -c 300 /dev/zero | tr '\\0' 'z' >track.params" "track.params: not a"
check_fault "a truncated track.csv" "head -c 2000 track.csv >x && mv x track.csv" "track.csv: line"
check_fault "an unknown phone" "sed -i '2s/ [a-z]*\$/ zz/' phones.lab" "not a phone of the phone set"
check_fault "an empty phones.lab" ": >phones.lab" "phones.lab: no labels"
echo "ok"
