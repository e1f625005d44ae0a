#!/usr/bin/env bash
# The main job on the bundled fixture: installs what is missing, builds, writes
# the synthetic talking-face corpus to out/fixture, checks it, summarises it, and
# draws a contact sheet of its frames with their landmarks (out/fixture-sheet.png).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"$top/scripts/install-deps.sh"
"$top/scripts/build.sh" "$top/build"
th="$top/build/app/talkinghead"
out="$top/out"
mkdir -p "$out"
rm -rf "$out/fixture"
"$th" fixture --out "$out/fixture" --takes 12 --seed 1 --contact-sheet "$out/fixture-sheet.png"
"$th" corpus check "$out/fixture"
"$th" corpus info "$out/fixture"
