// What of the libcamera backend runs without a camera: the format names, the
// choice of format and size, the YUYV/NV12 conversion, and the message when
// there is no camera. The request loop itself needs a camera.

#include <gtest/gtest.h>
#include <libcamera/formats.h>

#include "capture/libcamera_frame_source.h"
#include "capture/source_factory.h"

namespace th {
namespace {

TEST(LibcameraFormats, NamesMatchLibcameras)
{
	EXPECT_EQ(libcameraFormatName(libcamera::formats::MJPEG.fourcc()), "MJPG");
	EXPECT_EQ(libcameraFormatName(libcamera::formats::YUYV.fourcc()), "YUYV");
	EXPECT_EQ(libcameraFormatName(libcamera::formats::NV12.fourcc()), "NV12");
	EXPECT_EQ(libcameraFormatName(libcamera::formats::RGB888.fourcc()), "");
	EXPECT_EQ(libcameraFourcc("MJPG"), libcamera::formats::MJPEG.fourcc());
	EXPECT_EQ(libcameraFourcc("YUYV"), libcamera::formats::YUYV.fourcc());
	EXPECT_EQ(libcameraFourcc("NV12"), libcamera::formats::NV12.fourcc());
	EXPECT_EQ(libcameraFourcc("BGR3"), 0u);
}

TEST(LibcameraFormats, ChoosesTheNearest)
{
	const std::vector<LibcameraOffer> offers = {
		{ "YUYV", { { 640, 480 }, { 1280, 720 } } },
		{ "MJPG", { { 320, 240 }, { 1920, 1080 } } },
		{ "RGB888", { { 640, 480 } } },
	};
	LibcameraConfig want;
	want.width = 1280;
	want.height = 720;
	auto c = chooseLibcameraFormat(offers, want, "libcamera:0");
	ASSERT_TRUE(c) << c.error().message();
	EXPECT_EQ(c->format, "MJPG"); // preferred over YUYV, at its nearest size
	EXPECT_EQ(c->width, 1920);
	EXPECT_EQ(c->height, 1080);

	want.format = "YUYV";
	c = chooseLibcameraFormat(offers, want, "libcamera:0");
	ASSERT_TRUE(c);
	EXPECT_EQ(c->format, "YUYV");
	EXPECT_EQ(c->width, 1280);

	want.format = "NV12";
	c = chooseLibcameraFormat(offers, want, "libcamera:0");
	ASSERT_FALSE(c);
	EXPECT_EQ(c.error().code(), ErrorCode::Unsupported);
	EXPECT_NE(c.error().message().find("libcamera:0"), std::string::npos);
	EXPECT_NE(c.error().message().find("YUYV, MJPG, RGB888"), std::string::npos)
	        << c.error().message();

	want.format.clear();
	c = chooseLibcameraFormat({ { "RGB888", {} } }, want, "libcamera:0");
	ASSERT_FALSE(c);
	EXPECT_NE(c.error().message().find("none of MJPG, YUYV, NV12"), std::string::npos);

	// A size range: ask for what we want and let libcamera adjust it.
	c = chooseLibcameraFormat({ { "NV12", {} } }, want, "libcamera:0");
	ASSERT_TRUE(c);
	EXPECT_EQ(c->format, "NV12");
	EXPECT_EQ(c->width, 1280);
	EXPECT_EQ(c->height, 720);
}

// BT.601 limited-range YUV of pure red and pure blue.
constexpr uint8_t kRed[3] = { 81, 90, 240 };
constexpr uint8_t kBlue[3] = { 41, 240, 110 };

void expectNear(const cv::Vec3b &bgr, int b, int g, int r)
{
	EXPECT_NEAR(bgr[0], b, 8);
	EXPECT_NEAR(bgr[1], g, 8);
	EXPECT_NEAR(bgr[2], r, 8);
}

TEST(LibcameraConvert, Yuyv)
{
	// 4x2, red on the left, blue on the right, each row padded to 12 bytes
	// with bytes that must not show.
	const size_t stride = 12;
	std::vector<uint8_t> buf(stride * 2, 0xee);
	for (size_t row = 0; row < 2; row++) {
		uint8_t *p = buf.data() + row * stride;
		const uint8_t left[4] = { kRed[0], kRed[1], kRed[0], kRed[2] };
		const uint8_t right[4] = { kBlue[0], kBlue[1], kBlue[0], kBlue[2] };
		std::copy(left, left + 4, p);
		std::copy(right, right + 4, p + 4);
	}
	cv::Mat bgr;
	ASSERT_TRUE(convertLibcameraFrame("YUYV", 4, 2, buf.data(), stride, nullptr, 0, bgr));
	ASSERT_EQ(bgr.type(), CV_8UC3);
	ASSERT_EQ(bgr.cols, 4);
	ASSERT_EQ(bgr.rows, 2);
	for (int row = 0; row < 2; row++) {
		expectNear(bgr.at<cv::Vec3b>(row, 0), 0, 0, 255);
		expectNear(bgr.at<cv::Vec3b>(row, 1), 0, 0, 255);
		expectNear(bgr.at<cv::Vec3b>(row, 2), 255, 0, 0);
		expectNear(bgr.at<cv::Vec3b>(row, 3), 255, 0, 0);
	}
	EXPECT_FALSE(convertLibcameraFrame("YUYV", 4, 2, buf.data(), 6, nullptr, 0, bgr));
	EXPECT_FALSE(convertLibcameraFrame("YUYV", 3, 2, buf.data(), stride, nullptr, 0, bgr));
}

TEST(LibcameraConvert, Nv12)
{
	// 4x4: red top half, blue bottom half; planes apart, strides padded.
	const size_t stride = 8;
	std::vector<uint8_t> luma(stride * 4, 0xee), chroma(stride * 2, 0xee);
	for (size_t row = 0; row < 4; row++)
		std::fill_n(luma.data() + row * stride, 4, row < 2 ? kRed[0] : kBlue[0]);
	for (size_t row = 0; row < 2; row++)
		for (size_t i = 0; i < 2; i++) {
			const uint8_t *c = row == 0 ? kRed : kBlue;
			chroma[row * stride + 2 * i] = c[1];
			chroma[row * stride + 2 * i + 1] = c[2];
		}
	cv::Mat bgr;
	ASSERT_TRUE(convertLibcameraFrame("NV12", 4, 4, luma.data(), stride, chroma.data(), stride,
	                                  bgr));
	ASSERT_EQ(bgr.rows, 4);
	for (int col = 0; col < 4; col++) {
		expectNear(bgr.at<cv::Vec3b>(0, col), 0, 0, 255);
		expectNear(bgr.at<cv::Vec3b>(1, col), 0, 0, 255);
		expectNear(bgr.at<cv::Vec3b>(2, col), 255, 0, 0);
		expectNear(bgr.at<cv::Vec3b>(3, col), 255, 0, 0);
	}
	EXPECT_FALSE(convertLibcameraFrame("NV12", 4, 4, luma.data(), stride, nullptr, 0, bgr));
	EXPECT_FALSE(convertLibcameraFrame("NV12", 4, 3, luma.data(), stride, chroma.data(), stride,
	                                   bgr));
	EXPECT_FALSE(convertLibcameraFrame("RGB3", 4, 4, luma.data(), stride, nullptr, 0, bgr));
}

TEST(LibcameraUri, Parameters)
{
	auto uri = parseSourceUri("libcamera:0?width=1280&height=720&fps=60&format=yuyv");
	ASSERT_TRUE(uri);
	auto c = libcameraConfigFromUri(*uri);
	ASSERT_TRUE(c) << c.error().message();
	EXPECT_EQ(c->camera, "0");
	EXPECT_EQ(c->width, 1280);
	EXPECT_EQ(c->height, 720);
	EXPECT_EQ(c->fps, 60);
	EXPECT_EQ(c->format, "YUYV");
	for (const char *bad :
	     { "libcamera:0?format=RGB3", "libcamera:0?fps=0", "libcamera:0?size=640x480" }) {
		auto u = parseSourceUri(bad);
		ASSERT_TRUE(u);
		auto r = libcameraConfigFromUri(*u);
		ASSERT_FALSE(r) << bad;
		EXPECT_EQ(r.error().code(), ErrorCode::InvalidArgument);
		EXPECT_NE(r.error().message().find(bad), std::string::npos) << r.error().message();
	}
}

TEST(LibcameraNoCamera, SaysWhatWasFound)
{
	const LibcameraCameraList list = listLibcameraCameras();
	if (!list.cameras.empty())
		GTEST_SKIP() << "this machine has a camera: " << list.cameras[0].id;
	EXPECT_NE(list.reason.find("no camera"), std::string::npos) << list.reason;
	auto s = openFrameSource("libcamera:0?width=640&height=480");
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::NotFound);
	EXPECT_NE(s.error().message().find("libcamera:0"), std::string::npos);
	EXPECT_NE(s.error().message().find("libcamera found no camera"), std::string::npos)
	        << s.error().message();
	auto byId = openFrameSource("libcamera:/base/usb@1/cam");
	ASSERT_FALSE(byId);
	EXPECT_EQ(byId.error().code(), ErrorCode::NotFound);
}

} // namespace
} // namespace th
