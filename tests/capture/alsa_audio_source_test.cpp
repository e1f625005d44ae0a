// The ALSA backend through the real snd_pcm_* calls: alsa-lib's file plugin
// replays a raw tone, over the null PCM (unpaced) or over a test card whose
// clock the test drives and which overruns as a kernel driver does.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "alsa_test_card.h"
#include "capture/alsa_audio_source.h"
#include "capture/source_factory.h"
#include "platform/clock.h"
#include "temp_dir.h"

namespace th {
namespace {

constexpr int64_t kMs = 1000000;

// A second of a 440 Hz tone with a ramp, so that no two nearby frames repeat.
std::vector<int16_t> writeTone(const std::filesystem::path &path, int rate, int channels)
{
	std::vector<int16_t> samples;
	for (int i = 0; i < rate; i++)
		for (int c = 0; c < channels; c++)
			samples.push_back(static_cast<int16_t>(
			        8000 * std::sin(2 * M_PI * 440 * i / rate) + (i % 997) + 3000 * c));
	std::ofstream out(path, std::ios::binary);
	out.write(reinterpret_cast<const char *>(samples.data()),
	          static_cast<std::streamsize>(samples.size() * sizeof(int16_t)));
	return samples;
}

std::string nullSlaveConfig(const std::filesystem::path &infile)
{
	return "pcm.th_fixture { type file slave.pcm { type null } file \"/dev/null\" infile \"" +
	       infile.string() + "\" format \"raw\" }\n";
}

class AlsaCard : public ::testing::Test
{
protected:
	void SetUp() override
	{
		test::alsaTestCardReset();
		tone_ = writeTone(dir_ / "tone.raw", 48000, 1);
		config_.pcm = "th_card";
		config_.rate = 48000;
		config_.channels = 1;
		config_.periodMs = 10;
		config_.bufferMs = 40;
		config_.configText =
		        test::alsaTestCardConfig("th_card", (dir_ / "tone.raw").string());
		config_.clock = [] { return test::alsaTestCardNow(); };
	}

	test::TempDir dir_;
	std::vector<int16_t> tone_;
	AlsaCaptureConfig config_;
};

TEST(AlsaUri, Parameters)
{
	auto uri = parseSourceUri("alsa:hw:1,0?rate=44100&channels=2&period_ms=5");
	ASSERT_TRUE(uri);
	auto c = alsaConfigFromUri(*uri);
	ASSERT_TRUE(c) << c.error().message();
	EXPECT_EQ(c->pcm, "hw:1,0");
	EXPECT_EQ(c->rate, 44100);
	EXPECT_EQ(c->channels, 2);
	EXPECT_EQ(c->periodMs, 5);
	EXPECT_EQ(c->bufferMs, 20);

	for (const char *bad :
	     { "alsa:default?rat=48000", "alsa:default?rate=0", "alsa:default?channels=x",
	       "alsa:default?period_ms=10&buffer_ms=15" }) {
		auto u = parseSourceUri(bad);
		ASSERT_TRUE(u) << bad;
		auto r = alsaConfigFromUri(*u);
		ASSERT_FALSE(r) << bad;
		EXPECT_EQ(r.error().code(), ErrorCode::InvalidArgument);
		EXPECT_NE(r.error().message().find(bad), std::string::npos) << r.error().message();
	}
}

TEST(AlsaUri, UnknownDeviceIsNamed)
{
	auto s = openAudioSource("alsa:th_no_such_pcm?rate=16000");
	ASSERT_FALSE(s);
	EXPECT_NE(s.error().message().find("th_no_such_pcm"), std::string::npos)
	        << s.error().message();
}

TEST(AlsaFilePlugin, SamplesAreTheFile)
{
	test::TempDir dir;
	const std::vector<int16_t> tone = writeTone(dir / "tone.raw", 48000, 2);
	AlsaCaptureConfig config;
	config.pcm = "th_fixture";
	config.channels = 2;
	config.configText = nullSlaveConfig(dir / "tone.raw");
	auto source = AlsaAudioSource::open(config, "alsa:th_fixture");
	ASSERT_TRUE(source) << source.error().message();
	EXPECT_EQ((*source)->format().sampleRate, 48000);
	EXPECT_EQ((*source)->format().channels, 2);

	AudioBlock block;
	std::vector<int16_t> got;
	int64_t expectFirst = 0;
	while (got.size() < tone.size() / 2) {
		auto r = (*source)->read(block, 300);
		ASSERT_TRUE(r) << r.error().message();
		ASSERT_TRUE(*r);
		ASSERT_GT(block.frames(2), 0u);
		ASSERT_LE(block.frames(2), 300u);
		EXPECT_EQ(block.firstFrame, expectFirst);
		EXPECT_EQ(block.lostFrames, 0);
		EXPECT_EQ(block.clock, AudioClock::Monotonic);
		expectFirst += static_cast<int64_t>(block.frames(2));
		got.insert(got.end(), block.samples.begin(), block.samples.end());
	}
	ASSERT_TRUE(std::equal(got.begin(), got.end(), tone.begin()));
	EXPECT_EQ((*source)->overruns(), 0);
}

TEST_F(AlsaCard, NegotiatesWhatTheCardOffers)
{
	config_.rate = 96000; // the card stops at 48 kHz
	auto source = AlsaAudioSource::open(config_);
	ASSERT_TRUE(source) << source.error().message();
	EXPECT_EQ((*source)->format().sampleRate, 48000);
	EXPECT_EQ((*source)->periodFrames(), 480);
	EXPECT_EQ((*source)->bufferFrames(), 1920);

	config_.rate = 16000;
	config_.periodMs = 5;
	config_.bufferMs = 0;
	source = AlsaAudioSource::open(config_);
	ASSERT_TRUE(source) << source.error().message();
	EXPECT_EQ((*source)->format().sampleRate, 16000);
	EXPECT_EQ((*source)->periodFrames(), 80);
	EXPECT_EQ((*source)->bufferFrames(), 320);

	config_.channels = 6;
	source = AlsaAudioSource::open(config_);
	ASSERT_FALSE(source);
	EXPECT_EQ(source.error().code(), ErrorCode::Unsupported);
	EXPECT_NE(source.error().message().find("alsa:th_card"), std::string::npos);
	EXPECT_NE(source.error().message().find("6 channels"), std::string::npos)
	        << source.error().message();
}

TEST_F(AlsaCard, TimestampsFollowTheCard)
{
	auto source = AlsaAudioSource::open(config_);
	ASSERT_TRUE(source) << source.error().message();
	test::alsaTestCardAdvance(1000 * kMs);
	ASSERT_TRUE((*source)->start());
	AudioBlock block;
	for (int i = 0; i < 5; i++) {
		test::alsaTestCardAdvance(10 * kMs);
		auto r = (*source)->read(block, 480);
		ASSERT_TRUE(r && *r) << (r ? "end" : r.error().message());
		EXPECT_EQ(block.frames(1), 480u);
		EXPECT_EQ(block.firstFrame, 480 * i);
		EXPECT_EQ(block.timestampNs, 1000 * kMs + 10 * kMs * i);
		EXPECT_TRUE(std::equal(block.samples.begin(), block.samples.end(),
		                       tone_.begin() + 480 * i));
	}
}

TEST_F(AlsaCard, PcmTimestampsAreMonotonic)
{
	// Without a clock of its own the source uses alsa-lib's timestamps,
	// which for this card are CLOCK_MONOTONIC readings of alsa-lib's.
	config_.clock = nullptr;
	auto source = AlsaAudioSource::open(config_);
	ASSERT_TRUE(source) << source.error().message();
	const int64_t before = monotonicNs();
	ASSERT_TRUE((*source)->start());
	test::alsaTestCardAdvance(10 * kMs);
	AudioBlock block;
	auto r = (*source)->read(block, 480);
	ASSERT_TRUE(r && *r);
	EXPECT_EQ(block.clock, AudioClock::Monotonic);
	// The card's 10 ms are not alsa-lib's, so only the order is certain.
	EXPECT_LE(block.timestampNs, monotonicNs());
	EXPECT_GE(block.timestampNs, before - 10 * kMs);
}

TEST_F(AlsaCard, OverrunIsRecoveredAndItsGapCounted)
{
	auto source = AlsaAudioSource::open(config_);
	ASSERT_TRUE(source) << source.error().message();
	ASSERT_TRUE((*source)->start());
	AudioBlock block;
	test::alsaTestCardAdvance(10 * kMs);
	auto r = (*source)->read(block, 480);
	ASSERT_TRUE(r && *r);
	EXPECT_EQ(block.firstFrame, 0);
	EXPECT_EQ(block.timestampNs, 0);

	// 100 ms unread overflows the 40 ms buffer: the card stops, alsa-lib
	// reports -EPIPE, and the source restarts it. The restarted stream waits
	// one period for its first frames.
	test::alsaTestCardAdvance(100 * kMs);
	test::alsaTestCardSetWaitStep(10 * kMs);
	r = (*source)->read(block, 480);
	ASSERT_TRUE(r && *r) << (r ? "end" : r.error().message());
	EXPECT_EQ((*source)->overruns(), 1);
	EXPECT_EQ(test::alsaTestCardStarts(), 2);
	// The new block starts at 110 ms, when the card restarted: 100 ms after
	// the first block ended, which is 4800 frames at 48 kHz.
	EXPECT_EQ(block.timestampNs, 110 * kMs);
	EXPECT_EQ(block.lostFrames, 4800);
	EXPECT_EQ(block.firstFrame, 480 + 4800);
	EXPECT_EQ((*source)->lostFrames(), 4800);

	// And it carries on without another gap.
	test::alsaTestCardSetWaitStep(0);
	test::alsaTestCardAdvance(10 * kMs);
	r = (*source)->read(block, 480);
	ASSERT_TRUE(r && *r);
	EXPECT_EQ(block.firstFrame, 480 + 4800 + 480);
	EXPECT_EQ(block.lostFrames, 0);
	EXPECT_EQ((*source)->overruns(), 1);
}

TEST_F(AlsaCard, InterruptEndsABlockedRead)
{
	auto source = AlsaAudioSource::open(config_);
	ASSERT_TRUE(source) << source.error().message();
	ASSERT_TRUE((*source)->start());
	AlsaAudioSource &s = **source;
	Result<bool> result = false;
	AudioBlock block;
	// The card's clock stands still, so the read can only end by interrupt().
	std::thread reader([&] { result = s.read(block, 480); });
	s.interrupt();
	reader.join();
	ASSERT_FALSE(result);
	EXPECT_EQ(result.error().code(), ErrorCode::Timeout);
	EXPECT_TRUE(isPassingFault(result.error().code()));

	// The source is still good.
	test::alsaTestCardAdvance(10 * kMs);
	auto r = s.read(block, 480);
	ASSERT_TRUE(r && *r) << (r ? "end" : r.error().message());
	EXPECT_EQ(block.frames(1), 480u);
}

TEST_F(AlsaCard, DeadlineEndsAWait)
{
	auto source = AlsaAudioSource::open(config_);
	ASSERT_TRUE(source) << source.error().message();
	AudioBlock block;
	auto r = (*source)->readUntil(block, 480, monotonicNs() + 20 * kMs);
	ASSERT_FALSE(r);
	EXPECT_EQ(r.error().code(), ErrorCode::Timeout);
	EXPECT_NE(r.error().message().find("alsa:th_card"), std::string::npos);
}

TEST(AlsaDevices, ListSaysWhyWhenThereIsNoCard)
{
	const AlsaDeviceList list = listAlsaCaptureDevices();
	if (list.cards > 0 && !list.devices.empty())
		GTEST_SKIP() << "this machine has a sound card";
	EXPECT_FALSE(list.reason.empty());
}

} // namespace
} // namespace th
