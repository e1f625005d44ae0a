#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/frame_decoder.h"
#include "fake_v4l2_device.h"
#include "synthetic_take.h"

namespace th {
namespace {

// Six bars of known colour, 16 pixels wide each.
cv::Mat colourBars()
{
	const cv::Scalar colours[] = { { 0, 0, 255 },     { 0, 255, 0 }, { 255, 0, 0 },
		                       { 255, 255, 255 }, { 0, 0, 0 },   { 128, 128, 128 } };
	cv::Mat img(32, 96, CV_8UC3);
	for (int i = 0; i < 6; i++)
		img(cv::Rect(i * 16, 0, 16, 32)).setTo(colours[i]);
	return img;
}

void expectBars(const cv::Mat &decoded, const cv::Mat &bars, int tolerance)
{
	ASSERT_EQ(decoded.size(), bars.size());
	for (int i = 0; i < 6; i++) {
		const cv::Vec3b want = bars.at<cv::Vec3b>(16, i * 16 + 8);
		const cv::Vec3b got = decoded.at<cv::Vec3b>(16, i * 16 + 8);
		for (int c = 0; c < 3; c++)
			EXPECT_NEAR(got[c], want[c], tolerance) << "bar " << i << " channel " << c;
	}
}

CapturedFrame rawFrame(const std::vector<uint8_t> &bytes, const std::string &format, int w, int h)
{
	struct Bytes : FrameBuffer {
		std::vector<uint8_t> data;
		std::span<const uint8_t> bytes() const override { return data; }
	};
	auto b = std::make_shared<Bytes>();
	b->data = bytes;
	CapturedFrame f;
	f.buffer = b;
	f.pixelFormat = format;
	f.width = w;
	f.height = h;
	return f;
}

TEST(FrameDecoder, MjpegMatchesOpenCvsDecode)
{
	cv::Mat img(480, 640, CV_8UC3);
	cv::randu(img, 0, 255);
	cv::GaussianBlur(img, img, cv::Size(9, 9), 3);
	const std::vector<uint8_t> jpeg = test::toJpeg(img, 90);
	FrameDecoder d;
	cv::Mat bgr;
	ASSERT_TRUE(d.decode(rawFrame(jpeg, "MJPG", 640, 480), bgr));
	const cv::Mat reference = cv::imdecode(jpeg, cv::IMREAD_COLOR);
	ASSERT_EQ(bgr.size(), reference.size());
	EXPECT_LT(cv::norm(bgr, reference, cv::NORM_L1) / static_cast<double>(bgr.total() * 3),
	          1.0);
	// The buffer is reused for the next frame of the same size.
	const uint8_t *storage = bgr.data;
	ASSERT_TRUE(d.decodeJpeg(jpeg, bgr));
	EXPECT_EQ(bgr.data, storage);
}

TEST(FrameDecoder, CameraJpegWithoutHuffmanTables)
{
	// UVC cameras send MJPEG without DHT segments (the standard tables are implied).
	std::vector<uint8_t> jpeg = test::toJpeg(test::syntheticImage(3), 95);
	auto dht = [&] {
		for (size_t i = 2; i + 3 < jpeg.size(); i++)
			if (jpeg[i] == 0xFF && jpeg[i + 1] == 0xC4)
				return i;
		return std::string::npos;
	};
	int removed = 0;
	for (size_t at = dht(); at != std::string::npos; at = dht(), removed++) {
		const size_t len = size_t{ jpeg[at + 2] } << 8 | jpeg[at + 3];
		jpeg.erase(jpeg.begin() + static_cast<long>(at),
		           jpeg.begin() + static_cast<long>(at + 2 + len));
	}
	ASSERT_GT(removed, 0);
	FrameDecoder d;
	cv::Mat bgr;
	Status s = d.decodeJpeg(jpeg, bgr);
	ASSERT_TRUE(s) << s.error().message();
	EXPECT_NEAR(test::squarePosition(bgr), test::squarePosition(test::syntheticImage(3)), 1);
}

TEST(FrameDecoder, TruncatedOrForeignJpegIsCorrupt)
{
	std::vector<uint8_t> jpeg = test::toJpeg(colourBars());
	jpeg.resize(jpeg.size() / 2);
	FrameDecoder d;
	cv::Mat bgr;
	Status s = d.decodeJpeg(jpeg, bgr);
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::Corrupt);
	const std::vector<uint8_t> text = { 'n', 'o', 't', ' ', 'a', ' ', 'j', 'p', 'e', 'g' };
	s = d.decodeJpeg(text, bgr);
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::Corrupt);
}

TEST(FrameDecoder, YuyvAndNv12GiveKnownColours)
{
	const cv::Mat bars = colourBars();
	FrameDecoder d;
	for (const char *format : { "YUYV", "NV12" }) {
		SCOPED_TRACE(format);
		const std::vector<uint8_t> raw =
		        std::string(format) == "YUYV" ? test::toYuyv(bars) : test::toNv12(bars);
		cv::Mat bgr;
		ASSERT_TRUE(d.decode(rawFrame(raw, format, 96, 32), bgr));
		expectBars(bgr, bars, 3);
	}
}

TEST(FrameDecoder, ShortRawFramesAndUnknownFormatsAreRefused)
{
	FrameDecoder d;
	cv::Mat bgr;
	std::vector<uint8_t> yuyv = test::toYuyv(colourBars());
	yuyv.pop_back();
	Status s = d.decode(rawFrame(yuyv, "YUYV", 96, 32), bgr);
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::Corrupt);
	std::vector<uint8_t> nv12 = test::toNv12(colourBars());
	nv12.resize(96 * 32); // the Y plane alone
	s = d.decode(rawFrame(nv12, "NV12", 96, 32), bgr);
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::Corrupt);
	s = d.decode(rawFrame(nv12, "RGB3", 96, 32), bgr);
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::Unsupported);
}

} // namespace
} // namespace th
