#!/usr/bin/env bash
# The phone recogniser on real speech (docs/speech.md): Asterisk's English
# prompts, recorded by one woman (Debian's asterisk-core-sounds-en-wav, 8 kHz
# telephone audio; the transcripts from asterisk-core-sounds-en), scored by
# `eval phones --list` against each transcript force-aligned to its audio:
# on every second prompt with Debian's model, then with the model adapted
# (adapt-recogniser --list) to the other prompts, which it never heard.
# Prompts with symbols or digits the aligner would have to guess at (*, #, 1)
# and the notes of tones ([beep], <beep>, (tone plays)) are left out; so are
# the one-word ones.
#   scripts/eval-real-speech.sh [WORKDIR] [eval phones options...]
# (the options go to both runs; the second brings its own --acoustic-model)
# (default WORKDIR out/eval-real-speech). Needs a build in build/.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
th=${TH_BIN:-$top/build/app/talkinghead}
work=${1:-$top/out/eval-real-speech}
shift || true
sounds=/usr/share/asterisk/sounds/en_US_f_Allison
transcripts=/usr/share/doc/asterisk-core-sounds-en/core-sounds-en.txt.gz
for f in "$sounds" "$transcripts"; do
	if [ ! -e "$f" ]; then
		echo "eval-real-speech: $f is missing: install asterisk-core-sounds-en-wav and" \
			"asterisk-core-sounds-en (scripts/install-deps.sh); an image that leaves" \
			"/usr/share/doc out (a dpkg path-exclude) drops the transcripts" >&2
		exit 2
	fi
done
# Only a folder this script made (or an empty or missing one) is written into.
if [ -e "$work" ] && [ -n "$(ls -A "$work")" ] && [ ! -f "$work/.eval-real-speech" ]; then
	echo "eval-real-speech: $work exists and was not made by this script; not used" >&2
	exit 2
fi
mkdir -p "$work"
touch "$work/.eval-real-speech"
list="$work/recordings.tsv"
# "name: transcript" lines; a prompt of two words or more, letters and
# punctuation only.
zcat "$transcripts" | awk -v dir="$sounds" -F': ' '
	/^;/ || NF < 2 { next }
	{
		name = $1; text = substr($0, length($1) + 3)
		if (index(text, "[") || index(text, "<") || index(text, "(") || text ~ /[0-9*#@\/]/ ||
		    split(text, w, " ") < 2)
			next
		path = dir "/" name ".wav"
		if ((getline line < path) < 0) next
		close(path)
		print path "\t" text
	}' >"$list.tmp"
mv "$list.tmp" "$list"
awk 'NR % 2 == 1' "$list" >"$work/adapt.tsv"
awk 'NR % 2 == 0' "$list" >"$work/test.tsv"
echo "eval-real-speech: $(wc -l <"$list") recordings listed in $list; adapting to" \
	"$(wc -l <"$work/adapt.tsv"), scoring $(wc -l <"$work/test.tsv")" >&2
echo "eval-real-speech: Debian's en-us model:" >&2
"$th" eval phones --list "$work/test.tsv" --json "$work/phones.json" -q "$@"
"$th" adapt-recogniser --list "$work/adapt.tsv" --out "$work/adapted-model" -q
echo "eval-real-speech: adapted to the other prompts:" >&2
"$th" eval phones --list "$work/test.tsv" --acoustic-model "$work/adapted-model" \
	--json "$work/phones-adapted.json" -q "$@"
echo "eval-real-speech: figures in $work/phones.json and $work/phones-adapted.json"
