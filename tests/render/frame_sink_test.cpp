// The frame sinks every video-making command writes through: a PNG sequence,
// an MP4 file, and several at once with each frame composed once.

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "mp4_read_back.h"
#include "render/frame_outputs.h"
#include "render/frame_sink.h"
#include "render/video_writer.h"
#include "temp_dir.h"

namespace th {
namespace {

cv::Mat frame(int i)
{
	return cv::Mat(48, 64, CV_8UC3, cv::Scalar(20 * i, 100, 255 - 20 * i));
}

// Counts what reaches it, and fails on frame `failAt` and on close when asked.
class CountingSink : public FrameSink
{
public:
	CountingSink(int failAt, bool failClose, int &closed)
	        : failAt_(failAt), failClose_(failClose), closed_(closed)
	{}
	Status writeFrame(const cv::Mat &) override
	{
		if (frames == failAt_)
			return Error{ ErrorCode::Io, "counting: frame " + std::to_string(frames) };
		++frames;
		return {};
	}
	Status writeAudio(std::span<const int16_t> s) override
	{
		samples += static_cast<int>(s.size());
		return {};
	}
	Status close() override
	{
		++closed_;
		return failClose_ ? Status(Error{ ErrorCode::Io, "counting: close" }) : Status{};
	}
	int frames = 0, samples = 0;

private:
	int failAt_;
	bool failClose_;
	int &closed_;
};

TEST(FrameSinkTest, FrameFileNames)
{
	EXPECT_EQ(frameFileName(0), "frame_000000.png");
	EXPECT_EQ(frameFileName(1234567), "frame_1234567.png");
	EXPECT_TRUE(isFrameFileName("frame_000012.png"));
	EXPECT_TRUE(isFrameFileName("frame_00012.png")) << "an earlier version's name";
	EXPECT_FALSE(isFrameFileName("frame_0012.png"));
	EXPECT_FALSE(isFrameFileName("frame_00a012.png"));
	EXPECT_FALSE(isFrameFileName("frame_000012.jpg"));
	EXPECT_FALSE(isFrameFileName("notes.txt"));
}

TEST(FrameSinkTest, APngSequenceNumbersItsFramesAndDropsSound)
{
	test::TempDir dir;
	Result<std::unique_ptr<PngSequenceWriter>> w = PngSequenceWriter::open(dir / "f");
	ASSERT_TRUE(w) << w.error().message();
	for (int i = 0; i < 3; ++i)
		ASSERT_TRUE((*w)->writeFrame(frame(i)));
	const std::vector<int16_t> sound(100, 7);
	EXPECT_TRUE((*w)->writeAudio(sound));
	EXPECT_TRUE((*w)->close());
	EXPECT_EQ((*w)->framesWritten(), 3);
	const cv::Mat back = cv::imread((dir / "f" / "frame_000002.png").string());
	ASSERT_FALSE(back.empty());
	EXPECT_EQ(cv::norm(back, frame(2), cv::NORM_INF), 0);
	EXPECT_FALSE(fs::exists(dir / "f" / "frame_000003.png"));
	const Status bad = (*w)->writeFrame(cv::Mat());
	ASSERT_FALSE(bad);
	EXPECT_NE(bad.error().message().find("frame_000003.png"), std::string::npos)
	        << bad.error().message();
}

TEST(FrameSinkTest, SinksGetEveryFrameAndSampleAndAllAreClosed)
{
	int closed = 0;
	FrameSinks sinks;
	EXPECT_TRUE(sinks.empty());
	auto a = std::make_unique<CountingSink>(-1, true, closed);
	auto b = std::make_unique<CountingSink>(-1, false, closed);
	CountingSink *pa = a.get(), *pb = b.get();
	sinks.add(std::move(a));
	sinks.add(std::move(b));
	for (int i = 0; i < 4; ++i)
		ASSERT_TRUE(sinks.writeFrame(frame(i)));
	const std::vector<int16_t> sound(10, 1);
	ASSERT_TRUE(sinks.writeAudio(sound));
	EXPECT_EQ(pa->frames, 4);
	EXPECT_EQ(pb->frames, 4);
	EXPECT_EQ(pb->samples, 10);
	// The first sink's close fails; the second is closed all the same.
	const Status c = sinks.close();
	ASSERT_FALSE(c);
	EXPECT_EQ(c.error().message(), "counting: close");
	EXPECT_EQ(closed, 2);
}

TEST(FrameSinkTest, AFailingSinkStopsTheFrameWithItsFault)
{
	int closed = 0;
	FrameSinks sinks;
	sinks.add(std::make_unique<CountingSink>(1, false, closed));
	ASSERT_TRUE(sinks.writeFrame(frame(0)));
	const Status s = sinks.writeFrame(frame(1));
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().message(), "counting: frame 1");
}

// The MP4 writer and a PNG sequence side by side get the same frames, opened as a
// command's outputs.
TEST(FrameSinkTest, AnMp4AndAPngSequenceFromOneStream)
{
	test::TempDir dir;
	VideoFileFormat format;
	format.width = 64;
	format.height = 48;
	format.fps = 25;
	Result<FrameSinks> sinks = openFrameOutputs(dir / "v.mp4", dir / "f", format);
	ASSERT_TRUE(sinks) << sinks.error().message();
	for (int i = 0; i < 5; ++i)
		ASSERT_TRUE(sinks->writeFrame(frame(i)));
	ASSERT_TRUE(sinks->close());
	const test::ReadBack v = test::readBack(dir / "v.mp4");
	ASSERT_TRUE(v.opened);
	EXPECT_EQ(v.frames, 5);
	EXPECT_TRUE(fs::exists(dir / "f" / "frame_000004.png"));
}

TEST(FrameSinkTest, FrameOutputsLeaveOutAnEmptyPathAndRefuseABadFormat)
{
	test::TempDir dir;
	VideoFileFormat format;
	format.width = 64;
	format.height = 48;
	Result<FrameSinks> none = openFrameOutputs({}, {}, format);
	ASSERT_TRUE(none);
	EXPECT_TRUE(none->empty());
	Result<FrameSinks> pngs = openFrameOutputs({}, dir / "f", format);
	ASSERT_TRUE(pngs);
	ASSERT_TRUE(pngs->writeFrame(frame(0)));
	EXPECT_TRUE(fs::exists(dir / "f" / "frame_000000.png"));
	EXPECT_FALSE(fs::exists(dir / "v.mp4"));
	format.width = 63; // 4:2:0 needs an even width
	Result<FrameSinks> odd = openFrameOutputs(dir / "v.mp4", {}, format);
	ASSERT_FALSE(odd);
	EXPECT_EQ(odd.error().code(), ErrorCode::InvalidArgument) << odd.error().message();
}

} // namespace
} // namespace th
