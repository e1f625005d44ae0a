// The live MP4 sink keeps picture and sound in sync: frames placed by their time
// stamps (a dropped frame filled by repeating the one before), audio by its
// sample index (an overrun's gap filled with silence), audio from before the
// first frame cut. Checked by decoding the file with libavformat/libavcodec and
// finding a white flash in the picture and a click in the sound, made at the
// same instants.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "live/mp4_sink.h"
#include "mp4_read_back.h"
#include "temp_dir.h"
#include "write_faults.h"

namespace th {
namespace {

constexpr double kFps = 25;
constexpr int kRate = 16000;
constexpr int64_t kT0Ns = 5'000'000'000; // the source's clock at the first frame

// Mean brightness of every decoded frame, and the decoded sound on its time line.
struct Decoded {
	std::vector<double> luma;
	std::vector<float> audio; // mono
	double audioStart = 0;    // seconds of the first decoded sample
};

Decoded decode(const fs::path &path)
{
	test::ReadBack r = test::readBack(path);
	Decoded d;
	for (const cv::Mat &image : r.images) {
		const cv::Scalar m = cv::mean(image);
		d.luma.push_back((m[0] + m[1] + m[2]) / 3);
	}
	d.audio = std::move(r.audio);
	d.audioStart = r.audioStart;
	return d;
}

// Frames that are white (the flashes).
std::vector<int> flashes(const Decoded &d)
{
	std::vector<int> out;
	for (size_t k = 0; k < d.luma.size(); ++k)
		if (d.luma[k] > 180)
			out.push_back(static_cast<int>(k));
	return out;
}

// Times (seconds) where a click starts: the sound rises from near silence.
std::vector<double> clicks(const Decoded &d)
{
	std::vector<double> out;
	double quietUntil = -1;
	for (size_t i = 0; i < d.audio.size(); ++i) {
		const double t = d.audioStart + static_cast<double>(i) / kRate;
		if (std::abs(d.audio[i]) > 0.25f && t > quietUntil) {
			out.push_back(t);
			quietUntil = t + 0.1;
		}
	}
	return out;
}

struct Script {
	std::vector<int> flashAt{ 20, 40 }; // frames (and click times, k / fps)
	int frames = 50;
	int dropFrom = -1, dropTo = -1; // frames never delivered
	double audioLead = 0;           // seconds of audio before the first frame
	double overrunAt = -1;          // seconds: this much audio lost there...
	double overrunSeconds = 0.05;
};

struct Written {
	Decoded decoded;
	int64_t repeated = 0;
};

Written writeAndDecode(const Script &s, const fs::path &path)
{
	Written out;
	Result<std::unique_ptr<Mp4Sink>> sink =
	        Mp4Sink::open(path, cv::Size(64, 48), kFps, AudioFormat{ kRate, 1 });
	EXPECT_TRUE(sink) << sink.error().message();
	if (!sink)
		return out;
	// The audio: 10 ms blocks from audioLead before the first frame to the end.
	const int64_t first = -static_cast<int64_t>(s.audioLead * kRate);
	const int64_t end = static_cast<int64_t>(s.frames / kFps * kRate);
	auto isClick = [&](int64_t sample) {
		for (int f : s.flashAt) {
			const int64_t at = static_cast<int64_t>(std::llround(f / kFps * kRate));
			if (sample >= at && sample < at + 160)
				return true;
		}
		return false;
	};
	AudioBlock block;
	int64_t lost = 0;
	int64_t nextAudio = first;
	OutputFrame frame;
	for (int k = 0; k < s.frames; ++k) {
		// The audio up to this frame's time, then the frame: the order the
		// pipeline's threads happen to deliver them in does not matter.
		const int64_t upTo = static_cast<int64_t>(k / kFps * kRate);
		for (; nextAudio < upTo; nextAudio += 160) {
			const double t = static_cast<double>(nextAudio) / kRate;
			if (s.overrunAt >= 0 && lost == 0 && t >= s.overrunAt) {
				lost = static_cast<int64_t>(s.overrunSeconds * kRate);
				nextAudio += lost; // those samples never arrive
			}
			block.samples.assign(160, 0);
			for (int i = 0; i < 160; ++i)
				if (isClick(nextAudio + i))
					block.samples[static_cast<size_t>(i)] =
					        (i % 2) ? 20000 : -20000;
			block.firstFrame = nextAudio - first;
			block.timestampNs = kT0Ns + nextAudio * 1'000'000'000 / kRate;
			EXPECT_TRUE((*sink)->consumeAudio(block));
		}
		if (k >= s.dropFrom && k < s.dropTo)
			continue;
		const bool flash =
		        std::find(s.flashAt.begin(), s.flashAt.end(), k) != s.flashAt.end();
		frame.image = cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(flash ? 255 : 40));
		frame.timestampNs = kT0Ns + static_cast<int64_t>(k * 1e9 / kFps);
		EXPECT_TRUE((*sink)->consume(frame));
	}
	for (; nextAudio < end; nextAudio += 160) {
		block.samples.assign(160, 0);
		block.firstFrame = nextAudio - first;
		block.timestampNs = kT0Ns + nextAudio * 1'000'000'000 / kRate;
		EXPECT_TRUE((*sink)->consumeAudio(block));
	}
	EXPECT_TRUE((*sink)->finish());
	out.repeated = (*sink)->framesRepeated();
	out.decoded = decode(path);
	return out;
}

void expectInSync(const Written &r, const Script &s)
{
	ASSERT_EQ(r.decoded.luma.size(), static_cast<size_t>(s.frames));
	EXPECT_EQ(flashes(r.decoded), s.flashAt);
	const std::vector<double> c = clicks(r.decoded);
	ASSERT_EQ(c.size(), s.flashAt.size());
	for (size_t i = 0; i < c.size(); ++i) {
		const double video = s.flashAt[i] / kFps;
		// Within a frame, as the live command promises; in fact much closer.
		EXPECT_NEAR(c[i], video, 0.5 / kFps) << "flash " << i;
	}
}

TEST(Mp4Sink, PictureAndSoundAreInSync)
{
	test::TempDir dir;
	const Script s;
	const Written r = writeAndDecode(s, dir.path() / "a.mp4");
	EXPECT_EQ(r.repeated, 0);
	expectInSync(r, s);
}

TEST(Mp4Sink, ADroppedFrameIsFilledByTheOneBeforeAndSyncHolds)
{
	test::TempDir dir;
	Script s;
	s.dropFrom = 10;
	s.dropTo = 15;
	const Written r = writeAndDecode(s, dir.path() / "a.mp4");
	EXPECT_EQ(r.repeated, 5);
	expectInSync(r, s);
}

TEST(Mp4Sink, AnOverrunsGapIsSilenceAndDoesNotShiftTheSound)
{
	test::TempDir dir;
	Script s;
	s.overrunAt = 0.4;
	const Written r = writeAndDecode(s, dir.path() / "a.mp4");
	expectInSync(r, s);
}

TEST(Mp4Sink, AudioFromBeforeTheFirstFrameIsCut)
{
	test::TempDir dir;
	Script s;
	s.audioLead = 0.3;
	s.flashAt = { 5, 30 };
	const Written r = writeAndDecode(s, dir.path() / "a.mp4");
	expectInSync(r, s);
}

TEST(Mp4Sink, RefusesAFrameOfAnotherSize)
{
	test::TempDir dir;
	Result<std::unique_ptr<Mp4Sink>> sink =
	        Mp4Sink::open(dir.path() / "a.mp4", cv::Size(64, 48), kFps, AudioFormat{});
	ASSERT_TRUE(sink);
	EXPECT_FALSE((*sink)->wantsAudio());
	OutputFrame f;
	f.image = cv::Mat(40, 64, CV_8UC3, cv::Scalar::all(0));
	Status st = (*sink)->consume(f);
	ASSERT_FALSE(st);
	EXPECT_NE(st.error().message().find("a.mp4"), std::string::npos);
}

// `live --out` onto a full disk: the sink's error names the file and the fault,
// and an earlier file of that name is left as it was.
TEST(Mp4Sink, SurvivesWriteFaults)
{
	test::TempDir dir;
	test::checkWriteFaults(dir / "live.mp4", [&](const fs::path &p) -> Status {
		Result<std::unique_ptr<Mp4Sink>> sink =
		        Mp4Sink::open(p, cv::Size(64, 48), kFps, AudioFormat{ kRate, 1 });
		if (!sink)
			return sink.error();
		AudioBlock block;
		OutputFrame frame;
		for (int k = 0; k < 50; ++k) {
			block.samples.assign(static_cast<size_t>(kRate / kFps),
			                     static_cast<int16_t>(k * 50));
			block.firstFrame = static_cast<int64_t>(k * kRate / kFps);
			block.timestampNs = kT0Ns + static_cast<int64_t>(k * 1e9 / kFps);
			if (Status s = (*sink)->consumeAudio(block); !s)
				return s;
			frame.image = cv::Mat(48, 64, CV_8UC3, cv::Scalar::all((k * 5) % 256));
			frame.timestampNs = block.timestampNs;
			if (Status s = (*sink)->consume(frame); !s)
				return s;
		}
		return (*sink)->finish();
	});
}

} // namespace
} // namespace th
