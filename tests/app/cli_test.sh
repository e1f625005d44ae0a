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
# devices: every kind is listed; on a machine without cameras or sound cards
# (as here) each says so, and the command still succeeds.
devs=$("$th" devices 2>&1) || fail "devices exited non-zero: $devs"
for kind in "V4L2 cameras" "libcamera cameras" "ALSA capture devices"; do
	echo "$devs" | grep -q "$kind" || fail "devices does not list $kind: $devs"
done
if ! ls /dev/video* >/dev/null 2>&1; then
	echo "$devs" | grep -A1 "V4L2 cameras" | grep -q "none: " ||
		fail "devices with no /dev/video* does not say none: $devs"
fi
echo "cli: ok"
