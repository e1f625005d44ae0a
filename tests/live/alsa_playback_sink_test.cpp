// `live --play`: the sound played through alsa-lib, over its file plugin (a
// null device whose stream is written to a file: no sound card needed). What
// the sink is given reaches the device sample for sample; a device or URI that
// does not exist is a clear error naming it.

#include <cmath>
#include <fstream>
#include <iterator>
#include <vector>

#include <gtest/gtest.h>

#include "capture/alsa_playback.h"
#include "capture/source_factory.h"
#include "live/alsa_playback_sink.h"
#include "temp_dir.h"

namespace th {
namespace {

std::string fileDevice(const std::string &name, const fs::path &out)
{
	return "pcm." + name + " { type file slave.pcm { type null } file \"" + out.string() +
	       "\" format \"raw\" }";
}

std::vector<int16_t> readRaw(const fs::path &file)
{
	std::ifstream in(file, std::ios::binary);
	std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
	                        std::istreambuf_iterator<char>());
	std::vector<int16_t> samples(bytes.size() / 2);
	for (size_t i = 0; i < samples.size(); ++i)
		samples[i] = static_cast<int16_t>(static_cast<uint8_t>(bytes[2 * i]) |
		                                  (static_cast<uint8_t>(bytes[2 * i + 1]) << 8));
	return samples;
}

TEST(AlsaPlaybackSink, WhatItIsGivenReachesTheDeviceSampleForSample)
{
	test::TempDir dir;
	const fs::path out = dir.path() / "played.raw";
	const AudioFormat format{ 22050, 1 };
	Result<std::unique_ptr<AlsaPlaybackSink>> sink =
	        AlsaPlaybackSink::open("alsa:th_play", format, fileDevice("th_play", out));
	ASSERT_TRUE(sink.ok()) << sink.error().message();
	EXPECT_EQ((*sink)->name(), "--play alsa:th_play");
	EXPECT_TRUE((*sink)->wantsAudio());
	// A second of a tone, in the pipeline's 10 ms blocks.
	std::vector<int16_t> tone(22050);
	for (size_t i = 0; i < tone.size(); ++i)
		tone[i] = static_cast<int16_t>(
		        std::lround(8000 * std::sin(2 * M_PI * 440 * i / 22050.0)));
	for (size_t at = 0; at < tone.size(); at += 220) {
		AudioBlock b;
		b.samples.assign(tone.begin() + static_cast<std::ptrdiff_t>(at),
		                 tone.begin() + static_cast<std::ptrdiff_t>(
		                                        std::min(tone.size(), at + 220)));
		b.firstFrame = static_cast<int64_t>(at);
		ASSERT_TRUE((*sink)->consumeAudio(b).ok());
	}
	ASSERT_TRUE((*sink)->finish().ok());
	EXPECT_EQ((*sink)->faults(), 0u);
	sink->reset(); // closed: the file plugin has written everything
	EXPECT_EQ(readRaw(out), tone);
}

TEST(AlsaPlaybackSink, ADeviceOrURIThatIsWrongIsAClearError)
{
	const AudioFormat format{ 22050, 1 };
	Result<std::unique_ptr<AlsaPlaybackSink>> s =
	        AlsaPlaybackSink::open("alsa:th_nonesuch", format, "pcm.other { type null }");
	ASSERT_FALSE(s.ok());
	EXPECT_EQ(s.error().code(), ErrorCode::NotFound) << s.error().message();
	EXPECT_NE(s.error().message().find("th_nonesuch"), std::string::npos);

	s = AlsaPlaybackSink::open("file:/tmp/x.wav", format);
	ASSERT_FALSE(s.ok());
	EXPECT_NE(s.error().message().find("ALSA"), std::string::npos) << s.error().message();
	s = AlsaPlaybackSink::open("alsa:default?rate=48000", format);
	ASSERT_FALSE(s.ok());
	EXPECT_NE(s.error().message().find("rate"), std::string::npos) << s.error().message();
	s = AlsaPlaybackSink::open("alsa:default?latency_ms=1", format);
	ASSERT_FALSE(s.ok());
	EXPECT_NE(s.error().message().find("latency_ms"), std::string::npos) << s.error().message();
	// No sound to play (a camera drive without --audio).
	s = AlsaPlaybackSink::open("alsa:default", AudioFormat{});
	ASSERT_FALSE(s.ok());
	EXPECT_NE(s.error().message().find("no sound"), std::string::npos) << s.error().message();
}

} // namespace
} // namespace th
