#!/bin/bash
# talkinghead record end to end, on replayed fixture takes (paced at their
# real rate, as a camera delivers): takes of a set length, takes started and
# stopped by line commands, SIGINT, and kill -9 at three moments followed by
# the repair. Every recorded take is compared with its source by take_diff:
# frames byte for byte at the source's frame times, audio sample for sample.
# Then the real V4L2 backend in the real binary, against the fake camera put
# at a device path by LD_PRELOAD (fake_camera_preload.cpp), serving the
# source's MJPEG frames: the stored frames are the bytes it served, the frame
# times the device's, and an unplug mid-take is reopened with the gap kept.
# Last, camera and microphone together: the fake camera, and the ALSA file
# plugin reading the source's samples over the test sound card in real time
# (tests/capture/alsa_test_card.cpp): the audio is the source's, sample for
# sample, and its start time the capture time of its first sample within 1 ms.
# usage: record_cli_test.sh TALKINGHEAD TAKE_DIFF FAKE_CAMERA_PRELOAD ALSA_TEST_CARD
. "$(dirname "$0")/common.sh"
th=$1
diff_take=$2
preload=$(realpath "$3")
card=$(realpath "$4")

"$th" fixture --out "$tmp/src" --takes 2 --seed 3 >/dev/null 2>&1 || fail "fixture failed"
src=$tmp/src/takes/s0002 # 63 frames, 2.52 s
uri=take:$tmp/src/s0002

check_takes() { # corpus
	"$th" corpus check "$1" >/dev/null 2>&1 || fail "corpus check of $1: $("$th" corpus check "$1" 2>&1)"
	for t in "$1"/takes/*/; do
		"$diff_take" "$t" "$src" >/dev/null || fail "take_diff $t: $("$diff_take" "$t" "$src" 2>&1)"
	done
}

# Takes of 0.6 s one after another until the source ends.
out=$("$th" record --video "$uri" --corpus "$tmp/a" --take-seconds 0.6 </dev/null 2>&1) ||
	fail "record --take-seconds failed: $out"
echo "$out" | grep -q "FRAMING" && fail "a framing warning on the fixture's face: $out"
echo "$out" | grep -q "the source ended" || fail "record did not say why it ended: $out"
[ "$(ls "$tmp/a/takes" | wc -l)" -ge 3 ] || fail "fewer than 3 takes: $(ls "$tmp/a/takes")"
grep -q '"frame_count": 15' "$tmp/a/takes/take0001/take.json" || fail "take0001 is not 15 frames"
grep -q '"transcript": "but you he this know like more ever"' "$tmp/a/takes/take0001/take.json" ||
	fail "take0001 does not have the first prompt"
check_takes "$tmp/a"

# Waits up to SECONDS for PATTERN in FILE: a sanitizer build takes seconds to
# start, so every step below waits for the recorder to say where it is rather
# than for a fixed time.
wait_for() { # file, pattern, seconds
	local n
	for n in $(seq $((10 * $3))); do
		grep -q -- "$2" "$1" 2>/dev/null && return 0
		sleep 0.1
	done
	return 1
}

# Prompts with ids, started and stopped by line commands (a FIFO on stdin).
printf 'p1\tthe first prompt\np2\tthe second prompt\n' >"$tmp/prompts.txt"
mkfifo "$tmp/cmd"
"$th" record --video "$uri" --corpus "$tmp/b" --prompts "$tmp/prompts.txt" \
	--status-seconds 0.1 --no-framing-check <"$tmp/cmd" >"$tmp/b.log" 2>&1 &
pid=$!
exec 3>"$tmp/cmd"
wait_for "$tmp/b.log" " fps " 60 || fail "the recorder did not start: $(cat "$tmp/b.log")"
echo start >&3
wait_for "$tmp/b.log" "recording p1" 30 || fail "start did not start p1: $(cat "$tmp/b.log")"
sleep 0.8
echo stop >&3
wait_for "$tmp/b.log" "record: take p1" 30 || fail "stop did not end p1: $(cat "$tmp/b.log")"
echo quit >&3
exec 3>&-
wait $pid || fail "record with line commands failed: $(cat "$tmp/b.log")"
[ "$(ls "$tmp/b/takes")" = p1 ] || fail "expected take p1 alone: $(ls "$tmp/b/takes")"
# About 0.8 s between start and stop (20 frames at 25 fps); how long the
# shell's sleeps take on a loaded machine is not the recorder's doing, so only
# "some, and fewer than the whole source" is asserted.
frames=$(sed -n 's/.*"frame_count": \([0-9]*\).*/\1/p' "$tmp/b/takes/p1/take.json")
[ "$frames" -ge 5 ] && [ "$frames" -lt 63 ] || fail "a 0.8 s take has $frames frames"
grep -q '"transcript": "the first prompt"' "$tmp/b/takes/p1/take.json" || fail "p1's transcript"
check_takes "$tmp/b"
# The next session goes on at the next prompt.
out=$("$th" record --video "$uri" --corpus "$tmp/b" --prompts "$tmp/prompts.txt" \
	--take-seconds 0.4 </dev/null 2>&1) || fail "second session failed: $out"
echo "$out" | grep -q "1 of 2 prompts already recorded; going on at p2" ||
	fail "the second session did not resume: $out"
[ -d "$tmp/b/takes/p2" ] || fail "p2 was not recorded"
echo "$out" | grep -q "every prompt is recorded" || fail "did not stop after the prompts: $out"

# stdin at its end, with no --take-seconds or --auto: nothing can start a take,
# so it quits at once, with no take.
out=$("$th" record --video "$uri" --corpus "$tmp/c" --no-framing-check </dev/null 2>&1) ||
	fail "record with nothing on stdin failed: $out"
[ -z "$(ls "$tmp/c/takes")" ] || fail "a take without a command: $(ls "$tmp/c/takes")"

# SIGINT ends the take in progress and keeps it.
"$th" record --video "$uri" --corpus "$tmp/d" --take-seconds 60 --status-seconds 0.1 \
	--no-framing-check </dev/null >"$tmp/d.log" 2>&1 &
pid=$!
wait_for "$tmp/d.log" "recording take0001 0\.[3-9]" 60 || fail "no take to interrupt: $(cat "$tmp/d.log")"
kill -INT $pid
wait $pid || fail "record exited $? on SIGINT: $(cat "$tmp/d.log")"
grep -q "interrupted; finishing" "$tmp/d.log" || fail "SIGINT not reported: $(cat "$tmp/d.log")"
[ -d "$tmp/d/takes/take0001" ] || fail "the interrupted take was not kept: $(cat "$tmp/d.log")"
check_takes "$tmp/d"

# kill -9 at three moments after the first take began: finished takes stay
# intact, the one cut off is repaired with at most a second lost (against the
# last status line printed).
for delay in 0.9 1.5 2.2; do
	dir=$tmp/k$delay
	"$th" record --video "$uri" --corpus "$dir" --take-seconds 0.8 --status-seconds 0.1 \
		--no-framing-check </dev/null >"$dir.log" 2>&1 &
	pid=$!
	wait_for "$dir.log" "recording take0001" 60 || fail "no take began: $(cat "$dir.log")"
	sleep "$delay"
	kill -9 $pid
	wait $pid 2>/dev/null
	last=$(grep -o 'recording take[0-9]* [0-9.]* s' "$dir.log" | tail -1)
	out=$("$th" corpus repair "$dir" 2>&1) || fail "corpus repair after kill at $delay s: $out"
	if [ -n "$last" ]; then
		id=$(echo "$last" | awk '{print $2}')
		seen=$(echo "$last" | awk '{print $3}')
		if echo "$out" | grep -q "removed take $id"; then
			# Killed before the take's first flush: nothing was durable.
			awk -v s="$seen" 'BEGIN { exit !(s <= 1.0) }' ||
				fail "kill at $delay s: take $id removed after $seen s"
		elif echo "$out" | grep -q "repaired take $id"; then
			kept=$(sed -n 's/.*"duration": \([0-9.]*\).*/\1/p' "$dir/takes/$id/take.json")
			awk -v k="$kept" -v s="$seen" 'BEGIN { exit !(k >= s - 1.0) }' ||
				fail "kill at $delay s: take $id kept $kept s of at least $seen s"
		else
			# The kill fell between takes: the last one seen was committed.
			[ -d "$dir/takes/$id" ] || fail "kill at $delay s: take $id lost: $out"
		fi
	fi
	check_takes "$dir"
done

# A partial take is also repaired when the next session starts.
dir=$tmp/k0.9
"$th" record --video "$uri" --corpus "$dir" --take-seconds 1.2 --status-seconds 0.1 \
	--no-framing-check </dev/null >"$dir.log2" 2>&1 &
pid=$!
wait_for "$dir.log2" "recording take[0-9]* 0\.[5-9]" 60 || fail "no take began: $(cat "$dir.log2")"
kill -9 $pid
wait $pid 2>/dev/null
ls -a "$dir/takes" | grep -q '\.partial$' || fail "no partial take after the kill"
out=$("$th" record --video "$uri" --corpus "$dir" --take-seconds 0.4 --count 1 \
	--no-framing-check </dev/null 2>&1) || fail "record after a kill failed: $out"
echo "$out" | grep -q "repaired take" || fail "record did not repair on start: $out"
check_takes "$dir"

# The fake camera. A sanitizer build's runtime must come first among the
# libraries; the preloaded one is built with it, so the order does not matter.
"$diff_take" --extract "$src" "$tmp/frames" >/dev/null || fail "cannot extract the frames"
camera() { # record arguments...
	env LD_PRELOAD="$preload" TH_FAKE_CAMERA_FRAMES="$tmp/frames" \
		ASAN_OPTIONS="${ASAN_OPTIONS:-}:verify_asan_link_order=0" \
		"$th" record --video "v4l2:/dev/video-th0?width=360&height=288&fps=25" --audio none "$@"
}
out=$(camera --corpus "$tmp/cam" --take-seconds 0.8 --count 2 </dev/null 2>&1) ||
	fail "record from the fake camera failed: $out"
[ "$(ls "$tmp/cam/takes" | wc -l)" -eq 2 ] || fail "expected 2 camera takes: $out"
"$th" corpus check "$tmp/cam" >/dev/null 2>&1 || fail "corpus check of the camera takes"
for t in "$tmp"/cam/takes/*/; do
	r=$("$diff_take" --camera "$t" "$src" 25) || fail "camera take $t: $r"
	echo "$r" | grep -q "20 frames identical.* 1 stream segment" || fail "camera take $t: $r"
done
# --lock-exposure locks the camera's automatic controls after its settling time.
out=$(env LD_PRELOAD="$preload" TH_FAKE_CAMERA_FRAMES="$tmp/frames" \
	ASAN_OPTIONS="${ASAN_OPTIONS:-}:verify_asan_link_order=0" "$th" -v record \
	--video "v4l2:/dev/video-th0?width=360&height=288&fps=25" --audio none --corpus "$tmp/lock" \
	--take-seconds 1 --count 1 --no-framing-check --lock-exposure 0.3 </dev/null 2>&1) ||
	fail "record --lock-exposure failed: $out"
echo "$out" | grep -q "locked exposure=" || fail "the exposure was not locked: $out"
expect_error "--lock-exposure of a replayed take" "needs a v4l2: camera" \
	"$th" record --video "$uri" --corpus "$tmp/nolock" --lock-exposure 1
out=$(TH_FAKE_CAMERA_VANISH=500:400 camera --corpus "$tmp/unplug" --take-seconds 1.5 --count 1 \
	</dev/null 2>&1) || fail "record through an unplug failed: $out"
echo "$out" | grep -q "CAMERA LOST (reopening)" || fail "the unplug was not shown: $out"
r=$("$diff_take" --camera "$tmp/unplug/takes/take0001" "$src" 25) || fail "unplugged take: $r"
echo "$r" | grep -q "2 stream segment" || fail "the unplug's gap is not in the frame times: $r"
"$th" corpus check "$tmp/unplug" >/dev/null 2>&1 || fail "corpus check after the unplug"
# The framing check: the fake's test pattern has no face, and the status says so
# once dlib's detector (built on a side thread: seconds, more under a sanitizer)
# has looked. The recorder is interrupted once it has.
env LD_PRELOAD="$preload" ASAN_OPTIONS="${ASAN_OPTIONS:-}:verify_asan_link_order=0" \
	"$th" record --video "v4l2:/dev/video-th0?width=320&height=240&fps=15" --audio none \
	--corpus "$tmp/pattern" --take-seconds 60 --count 1 </dev/null >"$tmp/pattern.log" 2>&1 &
pid=$!
for _ in $(seq 600); do
	grep -q "FRAMING: no face in the frame" "$tmp/pattern.log" && break
	sleep 0.1
done
kill -INT $pid
wait $pid || fail "record from the pattern failed: $(cat "$tmp/pattern.log")"
grep -q "FRAMING: no face in the frame" "$tmp/pattern.log" ||
	fail "no framing warning in 60 s: $(cat "$tmp/pattern.log")"

# Camera and microphone. A second of ALSA buffer: a loaded machine (the
# sanitizer build's tests run two at a time) must not overrun the test card,
# whose clock is real time.
cat >"$tmp/alsa.conf" <<EOF
pcm_type.th_test_card { lib "$card" }
pcm.fixture { type file slave.pcm { type th_test_card } file "/dev/null"
	infile "$tmp/frames/audio.raw" format "raw" }
EOF
out=$(env ALSA_CONFIG_PATH="/usr/share/alsa/alsa.conf:$tmp/alsa.conf" TH_TEST_CARD_REALTIME=1 \
	TH_TEST_CARD_LOG="$tmp/card.log" LD_PRELOAD="$preload" TH_FAKE_CAMERA_FRAMES="$tmp/frames" \
	ASAN_OPTIONS="${ASAN_OPTIONS:-}:verify_asan_link_order=0" \
	"$th" record --video "v4l2:/dev/video-th0?width=360&height=288&fps=25" \
	--audio "alsa:fixture?rate=22050&channels=1&buffer_ms=1000" --corpus "$tmp/both" --take-seconds 0.8 \
	--count 2 --no-framing-check </dev/null 2>&1) || fail "record from camera and ALSA failed: $out"
"$th" corpus check "$tmp/both" >/dev/null 2>&1 || fail "corpus check of the ALSA takes: $out"
[ "$(ls "$tmp/both/takes" | wc -l)" -eq 2 ] || fail "expected 2 takes: $out"
for t in "$tmp"/both/takes/*/; do
	r=$("$diff_take" --camera "$t" "$src" 25) || fail "camera and ALSA take $t: $r"
	r=$("$diff_take" --alsa "$t" "$tmp/frames/audio.raw" "$tmp/card.log") ||
		fail "camera and ALSA take $t: $r"
	echo "$t: $r"
done

# Automatic takes: the same audio after a second of silence and before two.
# The take starts 0.3 s (--pre-roll) before the speech, and ends after 0.7 s
# of trailing silence.
head -c 44100 /dev/zero >"$tmp/second.raw"
cat "$tmp/second.raw" "$tmp/frames/audio.raw" "$tmp/second.raw" "$tmp/second.raw" >"$tmp/speech.raw"
sed "s|$tmp/frames/audio.raw|$tmp/speech.raw|" "$tmp/alsa.conf" >"$tmp/speech.conf"
out=$(env ALSA_CONFIG_PATH="/usr/share/alsa/alsa.conf:$tmp/speech.conf" TH_TEST_CARD_REALTIME=1 \
	TH_TEST_CARD_LOG="$tmp/card2.log" LD_PRELOAD="$preload" TH_FAKE_CAMERA_FRAMES="$tmp/frames" \
	ASAN_OPTIONS="${ASAN_OPTIONS:-}:verify_asan_link_order=0" \
	"$th" record --video "v4l2:/dev/video-th0?width=360&height=288&fps=25" \
	--audio "alsa:fixture?rate=22050&channels=1&buffer_ms=1000" --corpus "$tmp/auto" --auto --count 1 \
	--no-framing-check </dev/null 2>&1) || fail "record --auto failed: $out"
t=$tmp/auto/takes/take0001
r=$("$diff_take" --alsa "$t" "$tmp/speech.raw" "$tmp/card2.log") || fail "record --auto: $r"
first=$(echo "$r" | sed -n 's/.*from source sample \([0-9]*\);.*/\1/p')
awk -v k="$first" 'BEGIN { exit !(k >= 0.6 * 22050 && k <= 0.8 * 22050) }' ||
	fail "the automatic take starts at sample $first, not 0.3 s before the speech (22050)"
length=$(sed -n 's/.*"duration": \([0-9.]*\).*/\1/p' "$t/take.json")
awk -v d="$length" 'BEGIN { exit !(d >= 3.2 && d <= 3.9) }' ||
	fail "the automatic take lasts $length s, not 0.3 + 2.52 + 0.7"

# Bad input.
expect_error "no audio for a corpus with audio" "give an audio source" \
	"$th" record --video "file:$tmp/src/takes/s0001/video.avi" --audio none --corpus "$tmp/a" \
	--take-seconds 0.2
expect_error "a missing source" "nosuch" \
	"$th" record --video "take:$tmp/src/nosuch" --corpus "$tmp/e" --take-seconds 0.2
echo "record: all good"
