#include <cmath>

#include <GLES3/gl3.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "render/egl_context.h"
#include "render/face_texture.h"

namespace th {
namespace {

// A rectangle inside a 40x30 frame, and an image whose colour names its pixel
// (B = x, G = y) so that where a padded pixel's colour came from can be read off.
constexpr int kW = 40, kH = 30;
const cv::Rect kInside(10, 8, 18, 12);

cv::Mat rectangleMask()
{
	cv::Mat mask(kH, kW, CV_8UC1, cv::Scalar(0));
	mask(kInside).setTo(255);
	return mask;
}

cv::Mat coordinateImage(const cv::Mat &mask)
{
	cv::Mat bgr(kH, kW, CV_8UC3, cv::Scalar::all(0));
	for (int y = 0; y < kH; ++y)
		for (int x = 0; x < kW; ++x)
			if (mask.at<uint8_t>(y, x))
				bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uint8_t>(x),
				                                    static_cast<uint8_t>(y), 200);
	return bgr;
}

double distanceToRect(int x, int y, const cv::Rect &r)
{
	const int dx = std::max({ r.x - x, 0, x - (r.x + r.width - 1) });
	const int dy = std::max({ r.y - y, 0, y - (r.y + r.height - 1) });
	return std::hypot(dx, dy);
}

TEST(MaskPadding, FillsTheMarginFromTheNearestInsidePixel)
{
	const cv::Mat mask = rectangleMask();
	const int margin = 4;
	auto padding = MaskPadding::create(mask, margin);
	ASSERT_TRUE(padding.ok()) << padding.error().message();
	const cv::Mat bgr = coordinateImage(mask);
	cv::Mat rgba;
	padding->apply(bgr, rgba);
	ASSERT_EQ(rgba.type(), CV_8UC4);
	ASSERT_EQ(rgba.size(), mask.size());

	size_t padded = 0;
	for (int y = 0; y < kH; ++y)
		for (int x = 0; x < kW; ++x) {
			const cv::Vec4b p = rgba.at<cv::Vec4b>(y, x);
			EXPECT_EQ(p[3], 255);
			const double d = distanceToRect(x, y, kInside);
			if (d == 0) { // inside: the image's own pixel, as RGBA
				EXPECT_EQ(p[0], 200);
				EXPECT_EQ(p[1], y);
				EXPECT_EQ(p[2], x);
				continue;
			}
			if (d > margin + 0.5) { // far outside: left black
				EXPECT_EQ(p[0] + p[1] + p[2], 0) << x << "," << y;
				continue;
			}
			if (d <= margin - 0.5) { // well within the margin: filled
				ASSERT_EQ(p[0], 200) << x << "," << y;
				++padded;
				// The source is inside and about as near as the nearest one
				// (distanceTransform's 5x5 mask approximates the L2 distance).
				const int sx = p[2], sy = p[1];
				EXPECT_TRUE(kInside.contains(cv::Point(sx, sy)));
				EXPECT_LE(std::hypot(sx - x, sy - y), d + 1.0) << x << "," << y;
				// Straight out from a side, the nearest pixel is exact.
				if (y >= kInside.y && y < kInside.y + kInside.height) {
					EXPECT_EQ(sy, y);
				}
				if (x >= kInside.x && x < kInside.x + kInside.width) {
					EXPECT_EQ(sx, x);
				}
			}
		}
	EXPECT_GT(padded, 0u);
	EXPECT_GE(padding->paddedPixels(), padded);
}

TEST(MaskPadding, ReusesTheOutputAndPadsNothingWithoutAMargin)
{
	const cv::Mat mask = rectangleMask();
	auto padding = MaskPadding::create(mask, 3);
	ASSERT_TRUE(padding.ok());
	const cv::Mat bgr = coordinateImage(mask);
	cv::Mat rgba;
	padding->apply(bgr, rgba);
	const uint8_t *data = rgba.data;
	padding->apply(bgr, rgba);
	EXPECT_EQ(rgba.data, data); // no allocation per frame

	auto none = MaskPadding::create(mask, 0);
	ASSERT_TRUE(none.ok());
	EXPECT_EQ(none->paddedPixels(), 0u);
	cv::Mat plain;
	none->apply(bgr, plain);
	cv::Mat expected;
	cv::cvtColor(bgr, expected, cv::COLOR_BGR2RGBA);
	EXPECT_EQ(cv::norm(plain, expected, cv::NORM_INF), 0.0);
}

TEST(MaskPadding, RejectsBadMasks)
{
	EXPECT_FALSE(MaskPadding::create(cv::Mat(), 2).ok());
	EXPECT_FALSE(MaskPadding::create(cv::Mat(10, 10, CV_32FC1, cv::Scalar(1)), 2).ok());
	auto empty = MaskPadding::create(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), 2);
	ASSERT_FALSE(empty.ok());
	EXPECT_EQ(empty.error().code(), ErrorCode::InvalidArgument);
	EXPECT_NE(empty.error().message().find("no pixel inside"), std::string::npos);
	EXPECT_FALSE(MaskPadding::create(rectangleMask(), -1).ok());
}

TEST(FaceTexture, UploadsThePaddedImage)
{
	auto ctx = EglContext::create();
	if (!ctx)
		GTEST_SKIP() << ctx.error().message();
	const cv::Mat mask = rectangleMask();
	auto texture = FaceTexture::create(mask, 4);
	ASSERT_TRUE(texture.ok()) << texture.error().message();
	EXPECT_EQ((*texture)->size(), mask.size());
	EXPECT_NE((*texture)->texture(), 0u);
	ASSERT_TRUE((*texture)->update(coordinateImage(mask)).ok());

	// Read the texture back through a framebuffer: it is the padded image.
	GLuint fb = 0;
	glGenFramebuffers(1, &fb);
	glBindFramebuffer(GL_FRAMEBUFFER, fb);
	glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D,
	                       (*texture)->texture(), 0);
	ASSERT_EQ(glCheckFramebufferStatus(GL_FRAMEBUFFER),
	          static_cast<GLenum>(GL_FRAMEBUFFER_COMPLETE));
	cv::Mat read(kH, kW, CV_8UC4);
	glReadPixels(0, 0, kW, kH, GL_RGBA, GL_UNSIGNED_BYTE, read.data);
	glBindFramebuffer(GL_FRAMEBUFFER, 0);
	glDeleteFramebuffers(1, &fb);
	EXPECT_EQ(cv::norm(read, (*texture)->staging(), cv::NORM_INF), 0.0);
	EXPECT_EQ(read.at<cv::Vec4b>(kInside.y, kInside.x - 2),
	          cv::Vec4b(200, static_cast<uint8_t>(kInside.y), static_cast<uint8_t>(kInside.x),
	                    255));

	auto wrong = (*texture)->update(cv::Mat(kH + 1, kW, CV_8UC3, cv::Scalar::all(0)));
	ASSERT_FALSE(wrong.ok());
	EXPECT_EQ(wrong.error().code(), ErrorCode::InvalidArgument);
	EXPECT_FALSE((*texture)->update(cv::Mat(kH, kW, CV_8UC1, cv::Scalar(0))).ok());
	texture->reset(); // before the context
}

} // namespace
} // namespace th
