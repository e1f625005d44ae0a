#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "capture/speech_detector.h"

namespace th {
namespace {

constexpr int kRate = 16000;
constexpr int64_t kMs = 1'000'000;

// Feeds `ms` of 10 ms blocks of a tone of `amplitude` from time `at`.
int64_t feed(SpeechDetector &d, int64_t at, int ms, double amplitude)
{
	std::vector<int16_t> block(kRate / 100);
	for (int b = 0; b < ms / 10; b++) {
		for (size_t i = 0; i < block.size(); i++)
			block[i] = static_cast<int16_t>(amplitude *
			                                std::sin(static_cast<double>(i) * 0.3 + b));
		d.feed(block, 1, kRate, at);
		at += 10 * kMs;
	}
	return at;
}

TEST(SpeechDetector, SpeechAboveTheRoomStartsAndTrailingSilenceEndsIt)
{
	SpeechDetector d;
	int64_t t = feed(d, 0, 500, 30); // a quiet room
	EXPECT_FALSE(d.speaking());
	t = feed(d, t, 40, 8000); // shorter than minSpeechMs: not yet
	EXPECT_FALSE(d.speaking());
	t = feed(d, t, 560, 8000);
	EXPECT_TRUE(d.speaking());
	EXPECT_EQ(d.speechStartNs(), 500 * kMs);
	EXPECT_EQ(d.silenceStartNs(), 0);
	t = feed(d, t, 400, 30); // a pause within speech
	EXPECT_TRUE(d.speaking());
	t = feed(d, t, 100, 8000);
	t = feed(d, t, 800, 30);
	EXPECT_FALSE(d.speaking());
	EXPECT_EQ(d.silenceStartNs(), 1600 * kMs);
	EXPECT_EQ(d.speechStartNs(), 500 * kMs);
	(void)t;
}

TEST(SpeechDetector, ALouderRoomRaisesTheFloorInsteadOfCountingAsSpeech)
{
	SpeechDetector d;
	int64_t t = feed(d, 0, 500, 30);
	// A fan comes on: 12 dB up, below the 15 dB of speech, and the floor
	// follows it within its window.
	t = feed(d, t, 6000, 120);
	EXPECT_FALSE(d.speaking());
	EXPECT_GT(d.floorDb(), -60.0);
	t = feed(d, t, 200, 8000);
	EXPECT_TRUE(d.speaking());
}

TEST(SpeechDetector, RoomNoiseAfterDigitalSilenceEndsAsSpeechOnceTheWindowPasses)
{
	// A stream that starts with exact zeros, then a room: the noise is 40 dB
	// above the zeros and counts as speech at first, but once the zeros
	// have left the floor's window the floor is the room, and it ends.
	SpeechDetector d;
	int64_t t = feed(d, 0, 50, 0);
	t = feed(d, t, 1000, 30);
	EXPECT_TRUE(d.speaking());
	t = feed(d, t, 6000, 30);
	EXPECT_FALSE(d.speaking());
	(void)t;
}

TEST(SpeechDetector, DigitalSilenceIsAFloorToo)
{
	SpeechDetector d;
	int64_t t = feed(d, 0, 300, 0);
	EXPECT_FALSE(d.speaking());
	feed(d, t, 100, 3000);
	EXPECT_TRUE(d.speaking());
	EXPECT_EQ(d.speechStartNs(), 300 * kMs);
}

} // namespace
} // namespace th
