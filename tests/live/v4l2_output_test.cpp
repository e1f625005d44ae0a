// The virtual webcam writer's negotiation, conversion and fault handling,
// against the fake V4L2 device in output mode (there is no v4l2loopback here).

#include <cerrno>
#include <cstdlib>

#include <gtest/gtest.h>

#include "fake_v4l2_device.h"
#include "live/v4l2_output.h"

namespace th {
namespace {

using test::FakeV4l2Device;

constexpr const char *kPath = "/dev/video10";

struct OutputFake : FakeV4l2Device {
	OutputFake() { setOutputMode(); }
};

Result<std::unique_ptr<V4l2Output>> openFake(FakeV4l2Device &fake, int w = 64, int h = 48,
                                             double fps = 30)
{
	return V4l2Output::open(fake, kPath, w, h, fps);
}

TEST(V4l2Output, NegotiatesYuyvAtTheSizeAndRate)
{
	OutputFake fake;
	auto out = openFake(fake, 640, 480, 25);
	ASSERT_TRUE(out) << out.error().message();
	const v4l2_pix_format pix = fake.outputFormat();
	EXPECT_EQ(pix.pixelformat, static_cast<uint32_t>(V4L2_PIX_FMT_YUYV));
	EXPECT_EQ(pix.width, 640u);
	EXPECT_EQ(pix.height, 480u);
	EXPECT_EQ(pix.bytesperline, 1280u);
	const v4l2_fract t = fake.outputTimePerFrame();
	ASSERT_GT(t.numerator, 0u);
	EXPECT_DOUBLE_EQ(static_cast<double>(t.denominator) / t.numerator, 25.0);
	EXPECT_EQ((*out)->width(), 640);
	EXPECT_EQ((*out)->height(), 480);
	EXPECT_DOUBLE_EQ((*out)->fps(), 25.0);
	EXPECT_EQ(fake.openHandles(), 1);
	out->reset();
	EXPECT_EQ(fake.openHandles(), 0);
}

// Four patches side by side (white, black, red, blue), each 16 pixels wide.
cv::Mat patches()
{
	cv::Mat img(8, 64, CV_8UC3);
	const cv::Scalar colours[] = {
		{ 255, 255, 255 }, { 0, 0, 0 }, { 0, 0, 255 }, { 255, 0, 0 }
	};
	for (int i = 0; i < 4; i++)
		img(cv::Rect(16 * i, 0, 16, 8)).setTo(colours[i]);
	return img;
}

TEST(V4l2Output, WritesBt601LimitedRangeYuyv)
{
	OutputFake fake;
	auto out = openFake(fake, 64, 8);
	ASSERT_TRUE(out) << out.error().message();
	ASSERT_TRUE((*out)->write(patches()));
	ASSERT_EQ(fake.framesWritten(), 1u);
	const std::vector<uint8_t> f = fake.writtenFrame();
	ASSERT_EQ(f.size(), 64u * 8 * 2);
	// The YUYV bytes (Y0 Cb Y1 Cr) of the pixel pair at column x of row 3.
	auto pair = [&](int x) { return &f[(3 * 64 + static_cast<size_t>(x)) * 2]; };
	auto near = [](int got, double want) { return std::abs(got - want) <= 2; };
	// White and black: the ends of the limited luma range, neutral chroma.
	EXPECT_TRUE(near(pair(4)[0], 235)) << int(pair(4)[0]);
	EXPECT_TRUE(near(pair(4)[2], 235));
	EXPECT_TRUE(near(pair(4)[1], 128) && near(pair(4)[3], 128));
	EXPECT_TRUE(near(pair(20)[0], 16)) << int(pair(20)[0]);
	EXPECT_TRUE(near(pair(20)[1], 128) && near(pair(20)[3], 128));
	// Pure red and blue, from BT.601's matrix: Y = 16 + 65.481 R + 128.553 G +
	// 24.966 B, Cb = 128 - 37.797 R - 74.203 G + 112 B, Cr = 128 + 112 R -
	// 93.786 G - 18.214 B (R, G, B in 0..1).
	EXPECT_TRUE(near(pair(36)[0], 81.481)) << int(pair(36)[0]);
	EXPECT_TRUE(near(pair(36)[1], 90.203)) << int(pair(36)[1]);
	EXPECT_TRUE(near(pair(36)[3], 240)) << int(pair(36)[3]);
	EXPECT_TRUE(near(pair(52)[0], 40.966)) << int(pair(52)[0]);
	EXPECT_TRUE(near(pair(52)[1], 240)) << int(pair(52)[1]);
	EXPECT_TRUE(near(pair(52)[3], 109.786)) << int(pair(52)[3]);
}

// Every byte within one of the floating-point reference the fake camera uses
// for its own YUYV frames, on an image with every hue and a sharp edge.
TEST(V4l2Output, ConversionMatchesTheFloatingPointReference)
{
	cv::Mat img(32, 64, CV_8UC3);
	for (int r = 0; r < img.rows; r++)
		for (int c = 0; c < img.cols; c++)
			img.at<cv::Vec3b>(r, c) = { static_cast<uint8_t>(c * 4),
				                    static_cast<uint8_t>(r * 8),
				                    static_cast<uint8_t>(c < 32 ? 250 : 5) };
	const std::vector<uint8_t> want = test::toYuyv(img);
	std::vector<uint8_t> got(want.size());
	bgrToYuyv(img, got.data(), 64 * 2);
	int worst = 0;
	for (size_t i = 0; i < got.size(); i++)
		worst = std::max(worst, std::abs(int(got[i]) - int(want[i])));
	EXPECT_LE(worst, 1);
}

TEST(V4l2Output, RefusesAFrameOfAnotherSizeOrType)
{
	OutputFake fake;
	auto out = openFake(fake, 64, 48);
	ASSERT_TRUE(out) << out.error().message();
	const Status small = (*out)->write(cv::Mat(24, 32, CV_8UC3, cv::Scalar::all(0)));
	ASSERT_FALSE(small);
	EXPECT_EQ(small.error().code(), ErrorCode::InvalidArgument);
	EXPECT_NE(small.error().message().find("64x48"), std::string::npos)
	        << small.error().message();
	const Status grey = (*out)->write(cv::Mat(48, 64, CV_8UC1, cv::Scalar::all(0)));
	ASSERT_FALSE(grey);
	EXPECT_EQ(grey.error().code(), ErrorCode::InvalidArgument);
	EXPECT_EQ(fake.framesWritten(), 0u);
}

TEST(V4l2Output, RefusesAnOddWidthBeforeOpening)
{
	OutputFake fake;
	auto out = openFake(fake, 63, 48);
	ASSERT_FALSE(out);
	EXPECT_EQ(out.error().code(), ErrorCode::InvalidArgument);
	EXPECT_EQ(fake.opens(), 0);
}

TEST(V4l2Output, RefusesACaptureDeviceNamingItAndTheModule)
{
	FakeV4l2Device camera; // capture mode
	auto out = openFake(camera);
	ASSERT_FALSE(out);
	EXPECT_EQ(out.error().code(), ErrorCode::Unsupported);
	const std::string &m = out.error().message();
	EXPECT_NE(m.find(std::string(kPath) + " (Fake camera) is not a video output device"),
	          std::string::npos)
	        << m;
	EXPECT_NE(m.find("modprobe v4l2loopback exclusive_caps=1"), std::string::npos) << m;
	EXPECT_EQ(camera.openHandles(), 0);
}

TEST(V4l2Output, RefusesAFileThatIsNotAV4l2Device)
{
	auto out = V4l2Output::open("/dev/null", 64, 48, 30);
	ASSERT_FALSE(out);
	EXPECT_EQ(out.error().code(), ErrorCode::Unsupported);
	EXPECT_NE(out.error().message().find("/dev/null is not a V4L2 device"), std::string::npos)
	        << out.error().message();
}

TEST(V4l2Output, AMissingDeviceIsNotFoundNamingIt)
{
	auto out = V4l2Output::open("/dev/video-talkinghead-none", 64, 48, 30);
	ASSERT_FALSE(out);
	EXPECT_EQ(out.error().code(), ErrorCode::NotFound);
	EXPECT_NE(out.error().message().find("/dev/video-talkinghead-none"), std::string::npos);
}

TEST(V4l2Output, RefusesAnotherGrantedSizeOrFormat)
{
	OutputFake sized;
	sized.grantOutputSize(320, 240);
	auto out = openFake(sized, 640, 480);
	ASSERT_FALSE(out);
	EXPECT_EQ(out.error().code(), ErrorCode::Unsupported);
	EXPECT_NE(out.error().message().find("asked for YUYV 640x480, the driver granted YUYV "
	                                     "320x240"),
	          std::string::npos)
	        << out.error().message();

	OutputFake formatted;
	formatted.grantOutputFormat(V4L2_PIX_FMT_NV12);
	out = openFake(formatted, 640, 480);
	ASSERT_FALSE(out);
	EXPECT_NE(out.error().message().find("granted NV12 640x480"), std::string::npos)
	        << out.error().message();
}

TEST(V4l2Output, NoReaderSkipsTheFrameWithoutAnError)
{
	OutputFake fake;
	auto out = openFake(fake);
	ASSERT_TRUE(out) << out.error().message();
	const cv::Mat frame(48, 64, CV_8UC3, cv::Scalar(10, 20, 30));
	fake.setWriteError(EAGAIN);
	EXPECT_TRUE((*out)->write(frame));
	EXPECT_TRUE((*out)->write(frame));
	EXPECT_EQ((*out)->skipped(), 2u);
	EXPECT_EQ((*out)->written(), 0u);
	fake.setWriteError(0);
	EXPECT_TRUE((*out)->write(frame));
	EXPECT_EQ((*out)->skipped(), 2u);
	EXPECT_EQ((*out)->written(), 1u);
	EXPECT_EQ(fake.framesWritten(), 1u);
}

TEST(V4l2Output, AVanishedDeviceIsDeviceLost)
{
	OutputFake fake;
	auto out = openFake(fake);
	ASSERT_TRUE(out) << out.error().message();
	fake.vanish();
	const Status s = (*out)->write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(0)));
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::DeviceLost);
	EXPECT_NE(s.error().message().find(kPath), std::string::npos);
	EXPECT_EQ((*out)->skipped(), 0u);
}

TEST(V4l2Output, OtherWriteFaultsAreIoNamingTheDevice)
{
	OutputFake fake;
	auto out = openFake(fake);
	ASSERT_TRUE(out) << out.error().message();
	const cv::Mat frame(48, 64, CV_8UC3, cv::Scalar::all(0));
	fake.setWriteError(EIO);
	Status s = (*out)->write(frame);
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::Io);
	EXPECT_NE(s.error().message().find(kPath), std::string::npos);

	fake.setWriteError(0);
	fake.setWriteLimit(1000);
	s = (*out)->write(frame);
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::Io);
	EXPECT_NE(s.error().message().find("took 1000 of 6144 bytes"), std::string::npos)
	        << s.error().message();
	EXPECT_EQ((*out)->written(), 0u);
}

} // namespace
} // namespace th
