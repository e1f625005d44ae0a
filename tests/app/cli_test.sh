#!/usr/bin/env bash
# Every command documents itself; usage errors exit 2 with a message.
set -u
th=$1
fail() { echo "FAIL: $*"; exit 1; }

"$th" --help | grep -q fixture || fail "--help does not list fixture"
for cmd in "fixture" "corpus" "corpus check" "corpus info"; do
	# shellcheck disable=SC2086
	out=$("$th" $cmd --help 2>&1) || fail "'$cmd --help' exited non-zero"
	[ -n "$out" ] || fail "'$cmd --help' printed nothing"
done

"$th" >/dev/null 2>&1; [ $? -eq 2 ] || fail "no command should exit 2"
"$th" nonsense >/dev/null 2>&1; [ $? -eq 2 ] || fail "an unknown command should exit 2"
"$th" fixture >/dev/null 2>&1; [ $? -eq 2 ] || fail "fixture without --out should exit 2"
"$th" fixture --out /tmp/never --takes 0 >/dev/null 2>&1; [ $? -eq 2 ] || fail "--takes 0 should exit 2"
msg=$("$th" corpus info /nonexistent/corpus 2>&1); [ $? -ne 0 ] || fail "info on a missing corpus succeeded"
echo "$msg" | grep -q "/nonexistent/corpus" || fail "the message does not name the corpus: $msg"
echo "cli: ok"
