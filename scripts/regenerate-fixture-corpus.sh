#!/usr/bin/env bash
# Regenerates the committed fixture corpus (fixtures/corpus) from the arguments
# recorded in fixtures/corpus/generation.json. Run after a deliberate change to
# the fixture generator; tests/fixtures checks that the committed corpus equals a
# fresh generation.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
th=${TH_BIN:-$top/build/app/talkinghead}
dest=$top/fixtures/corpus
args=$(python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print(j["takes"], j["seed"], j["quality"], j["blink_rate"])' "$dest/generation.json")
read -r takes seed quality blinks <<<"$args"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$th" fixture --out "$tmp/corpus" --takes "$takes" --seed "$seed" --quality "$quality" --blink-rate "$blinks" -q
cp "$dest/generation.json" "$tmp/corpus/"
rm -rf "$dest"
mv "$tmp/corpus" "$dest"
echo "fixtures/corpus regenerated: $takes takes, seed $seed, quality $quality, $blinks blinks a minute"
