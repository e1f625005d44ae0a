#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include "mp4_read_back.h"
#include "render/video_writer.h"
#include "write_faults.h"

namespace th {
namespace {

using test::readBack;
using test::ReadBack;

constexpr int kWidth = 160;
constexpr int kHeight = 120;
constexpr double kFps = 25;
constexpr int kRate = 22050;

// A smooth frame that changes with k: gradients and a moving square.
cv::Mat testFrame(int k)
{
	cv::Mat bgr(kHeight, kWidth, CV_8UC3);
	for (int y = 0; y < kHeight; ++y)
		for (int x = 0; x < kWidth; ++x)
			bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uint8_t>(x * 255 / kWidth),
			                                    static_cast<uint8_t>(y * 255 / kHeight),
			                                    static_cast<uint8_t>((k * 5) % 256));
	cv::rectangle(bgr, cv::Rect(10 + k, 30, 24, 24), cv::Scalar(255, 255, 255), cv::FILLED);
	return bgr;
}

std::vector<int16_t> tone(int frames, int channels)
{
	std::vector<int16_t> out;
	for (int i = 0; i < frames; ++i)
		for (int c = 0; c < channels; ++c)
			out.push_back(static_cast<int16_t>(
			        8000 * std::sin(2 * std::numbers::pi * 440 * i / kRate)));
	return out;
}

fs::path tempDir()
{
	fs::path dir = fs::temp_directory_path() /
	               ("th_video_writer_" + std::to_string(::getpid()) + "_" +
	                ::testing::UnitTest::GetInstance()->current_test_info()->name());
	fs::remove_all(dir);
	fs::create_directories(dir);
	return dir;
}

double meanAbsDiff(const cv::Mat &a, const cv::Mat &b)
{
	cv::Mat d;
	cv::absdiff(a, b, d);
	const cv::Scalar m = cv::mean(d);
	return (m[0] + m[1] + m[2]) / 3;
}

TEST(Mp4WriterTest, WritesH264AndAacThatReadBack)
{
	const fs::path dir = tempDir();
	const fs::path file = dir / "out.mp4";
	Result<std::unique_ptr<Mp4Writer>> w =
	        Mp4Writer::open(file, { kWidth, kHeight, kFps, kRate, 1, 18 });
	ASSERT_TRUE(w.ok()) << w.error().message();
	EXPECT_EQ((*w)->videoEncoder(), "libx264"); // Debian's FFmpeg has it
	// 2 s of each, the audio in uneven pieces between the frames.
	const std::vector<int16_t> audio = tone(2 * kRate, 1);
	size_t sent = 0;
	for (int k = 0; k < 50; ++k) {
		ASSERT_TRUE((*w)->writeFrame(testFrame(k)).ok());
		const size_t upTo = std::min(audio.size(), (static_cast<size_t>(k) + 1) * 907);
		ASSERT_TRUE((*w)->writeAudio(std::span(audio).subspan(sent, upTo - sent)).ok());
		sent = upTo;
	}
	ASSERT_TRUE((*w)->writeAudio(std::span(audio).subspan(sent)).ok());
	EXPECT_FALSE(fs::exists(file)); // not before close
	Status s = (*w)->close();
	ASSERT_TRUE(s.ok()) << s.error().message();
	EXPECT_TRUE((*w)->close().ok()); // again: nothing to do
	EXPECT_EQ((*w)->framesWritten(), 50);
	EXPECT_EQ((*w)->audioFramesWritten(), 2 * kRate);
	ASSERT_TRUE(fs::exists(file));
	for (const fs::directory_entry &e : fs::directory_iterator(dir))
		EXPECT_EQ(e.path().filename(), "out.mp4") << "left behind: " << e.path();

	const ReadBack r = readBack(file);
	ASSERT_TRUE(r.opened);
	EXPECT_EQ(r.videoCodec, AV_CODEC_ID_H264);
	EXPECT_EQ(r.audioCodec, AV_CODEC_ID_AAC);
	EXPECT_EQ(r.width, kWidth);
	EXPECT_EQ(r.height, kHeight);
	EXPECT_EQ(r.sampleRate, kRate);
	EXPECT_EQ(r.channels, 1);
	EXPECT_EQ(r.frames, 50);
	EXPECT_NEAR(r.videoSeconds, 2.0, 1e-6);
	EXPECT_NEAR(r.audioSeconds, 2.0, 0.01);
	EXPECT_LE(std::abs(r.videoSeconds - r.audioSeconds), 1 / kFps);
	// Every sample comes back, plus AAC's priming and padding (which players
	// skip by the edit list that gives the 2 s above): at most two frames more.
	EXPECT_GE(r.samples, 2 * kRate);
	EXPECT_LE(r.samples, 2 * kRate + 2 * 1024);
	EXPECT_NEAR(r.audioPeak, 8000.0 / 32768, 0.05);
	ASSERT_EQ(r.images.size(), 50u);
	for (int k : { 0, 24, 49 })
		EXPECT_LT(meanAbsDiff(r.images[static_cast<size_t>(k)], testFrame(k)), 3.0) << k;
	// And frames come back in order: frame 24 is not frame 0.
	EXPECT_GT(meanAbsDiff(r.images[24], testFrame(0)), 10.0);
	fs::remove_all(dir);
}

TEST(Mp4WriterTest, WritesVideoOnlyAndStereo)
{
	const fs::path dir = tempDir();
	Result<std::unique_ptr<Mp4Writer>> silent =
	        Mp4Writer::open(dir / "silent.mp4", { kWidth, kHeight, 30, 0, 0, 23 });
	ASSERT_TRUE(silent.ok()) << silent.error().message();
	for (int k = 0; k < 15; ++k)
		ASSERT_TRUE((*silent)->writeFrame(testFrame(k)).ok());
	Status noAudio = (*silent)->writeAudio(tone(100, 1));
	ASSERT_FALSE(noAudio.ok());
	EXPECT_EQ(noAudio.error().code(), ErrorCode::InvalidArgument);
	ASSERT_TRUE((*silent)->close().ok());
	const ReadBack a = readBack(dir / "silent.mp4");
	EXPECT_EQ(a.frames, 15);
	EXPECT_EQ(a.audioCodec, AV_CODEC_ID_NONE);
	EXPECT_NEAR(a.videoSeconds, 0.5, 1e-6);

	Result<std::unique_ptr<Mp4Writer>> stereo =
	        Mp4Writer::open(dir / "stereo.mp4", { kWidth, kHeight, kFps, 48000, 2, 23 });
	ASSERT_TRUE(stereo.ok()) << stereo.error().message();
	for (int k = 0; k < 5; ++k)
		ASSERT_TRUE((*stereo)->writeFrame(testFrame(k)).ok());
	ASSERT_TRUE((*stereo)->writeAudio(std::vector<int16_t>(2 * 9600, 1000)).ok());
	EXPECT_FALSE((*stereo)->writeAudio(std::vector<int16_t>(3, 0)).ok()); // half a frame
	ASSERT_TRUE((*stereo)->close().ok());
	const ReadBack b = readBack(dir / "stereo.mp4");
	EXPECT_EQ(b.channels, 2);
	EXPECT_EQ(b.sampleRate, 48000);
	EXPECT_LE(std::abs(b.videoSeconds - b.audioSeconds), 1 / kFps);
	fs::remove_all(dir);
}

TEST(Mp4WriterTest, RejectsBadFormatsAndFrames)
{
	const fs::path dir = tempDir();
	auto code = [&](const VideoFileFormat &f) {
		Result<std::unique_ptr<Mp4Writer>> w = Mp4Writer::open(dir / "x.mp4", f);
		EXPECT_FALSE(w.ok());
		if (w.ok())
			return ErrorCode::Internal;
		EXPECT_NE(w.error().message().find("x.mp4"), std::string::npos)
		        << w.error().message();
		return w.error().code();
	};
	EXPECT_EQ(code({ 161, 120, kFps, 0, 0, 18 }), ErrorCode::InvalidArgument); // odd width
	EXPECT_EQ(code({ 0, 120, kFps, 0, 0, 18 }), ErrorCode::InvalidArgument);
	EXPECT_EQ(code({ kWidth, kHeight, 0, 0, 0, 18 }), ErrorCode::InvalidArgument);
	EXPECT_EQ(code({ kWidth, kHeight, kFps, kRate, 3, 18 }), ErrorCode::InvalidArgument);
	EXPECT_EQ(code({ kWidth, kHeight, kFps, 12345, 1, 18 }), ErrorCode::InvalidArgument);
	EXPECT_EQ(code({ kWidth, kHeight, kFps, 0, 0, 99 }), ErrorCode::InvalidArgument);

	Result<std::unique_ptr<Mp4Writer>> missing =
	        Mp4Writer::open(dir / "no" / "such" / "x.mp4", { kWidth, kHeight, kFps, 0, 0, 18 });
	ASSERT_FALSE(missing.ok());
	EXPECT_EQ(missing.error().code(), ErrorCode::NotFound);

	Result<std::unique_ptr<Mp4Writer>> w =
	        Mp4Writer::open(dir / "y.mp4", { kWidth, kHeight, kFps, kRate, 1, 18 });
	ASSERT_TRUE(w.ok());
	EXPECT_FALSE((*w)->writeFrame(cv::Mat(kHeight, kWidth + 2, CV_8UC3)).ok());
	EXPECT_FALSE((*w)->writeFrame(cv::Mat(kHeight, kWidth, CV_8UC1)).ok());
	EXPECT_FALSE((*w)->writeFrame(cv::Mat()).ok());
	Status empty = (*w)->close();
	ASSERT_FALSE(empty.ok()); // no frames
	EXPECT_NE(empty.error().message().find("no video frames"), std::string::npos);
	EXPECT_FALSE((*w)->writeFrame(testFrame(0)).ok()); // after close
	w->reset();
	EXPECT_FALSE(fs::exists(dir / "y.mp4"));
	fs::remove_all(dir);
}

// A writer destroyed without close() leaves neither the file nor its temporary.
TEST(Mp4WriterTest, AbandonedWriterLeavesNothing)
{
	const fs::path dir = tempDir();
	{
		Result<std::unique_ptr<Mp4Writer>> w =
		        Mp4Writer::open(dir / "gone.mp4", { kWidth, kHeight, kFps, kRate, 1, 18 });
		ASSERT_TRUE(w.ok());
		for (int k = 0; k < 5; ++k)
			ASSERT_TRUE((*w)->writeFrame(testFrame(k)).ok());
		ASSERT_TRUE((*w)->writeAudio(tone(5000, 1)).ok());
	}
	EXPECT_TRUE(fs::is_empty(dir));
	fs::remove_all(dir);
}

TEST(Mp4WriterTest, SurvivesWriteFaults)
{
	// A second of video and sound, as `synth`, `render` and `live --out` write it.
	const fs::path dir = tempDir();
	test::checkWriteFaults(dir / "out.mp4", [&](const fs::path &p) -> Status {
		Result<std::unique_ptr<Mp4Writer>> w =
		        Mp4Writer::open(p, { kWidth, kHeight, kFps, kRate, 1, 18 });
		if (!w)
			return w.error();
		for (int k = 0; k < 25; ++k)
			if (Status s = (*w)->writeFrame(testFrame(k)); !s)
				return s;
		if (Status s = (*w)->writeAudio(tone(kRate, 1)); !s)
			return s;
		return (*w)->close();
	});
	fs::remove_all(dir);
}

} // namespace
} // namespace th
