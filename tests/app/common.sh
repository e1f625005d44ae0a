# Shared by the end-to-end tests of the talkinghead command: a scratch folder
# removed on exit, and the two checks every test makes.
# shellcheck shell=bash
set -u
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
# Bad input: a non-zero exit that is not a crash, and a message that says what.
expect_error() { # description, text the message must contain, command...
	local what=$1 needle=$2; shift 2
	out=$("$@" 2>&1)
	local rc=$?
	[ $rc -ne 0 ] || fail "$what: exited 0"
	[ $rc -lt 128 ] || fail "$what: crashed (exit $rc): $out"
	echo "$out" | grep -qF -- "$needle" || fail "$what: message does not mention '$needle': $out"
}
# A corpus of the given takes of the fixture corpus $corpus.
subset() { # dir, take ids...
	local dir=$1; shift
	mkdir -p "$dir/takes"
	for t in "$@"; do cp -a "$corpus/takes/$t" "$dir/takes/"; done
	python3 - "$corpus/corpus.json" "$dir/corpus.json" "$@" <<'PY' || fail "could not write corpus.json"
import json, sys
j = json.load(open(sys.argv[1]))
j["takes"] = sys.argv[3:]
json.dump(j, open(sys.argv[2], "w"), indent=2)
PY
}
# The fixture corpus copied to $tmp/c, a model trained on 12 of its frames
# ($tmp/model) and every take tracked with it; with "codebook", also the
# codebook of the tracked takes ($tmp/cb).
prepare_tracked_corpus() { # talkinghead, corpus folder, [codebook]
	cp -a "$2" "$tmp/c"
	"$1" train --corpus "$tmp/c" --count 12 --out "$tmp/model" >/dev/null || fail "train failed"
	"$1" track --model "$tmp/model" --corpus "$tmp/c" -q >/dev/null || fail "track --corpus failed"
	if [ "${3:-}" = codebook ]; then
		"$1" codebook --corpus "$tmp/c" --model "$tmp/model" --out "$tmp/cb" >/dev/null ||
			fail "codebook failed"
	fi
}
