#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "capture/jpeg_header.h"

namespace th {
namespace {

TEST(JpegHeader, ReadsTheFrameSize)
{
	std::vector<uint8_t> jpeg;
	ASSERT_TRUE(cv::imencode(".jpg", cv::Mat(288, 360, CV_8UC3, cv::Scalar(1, 2, 3)), jpeg));
	auto s = jpegFrameSize(jpeg);
	ASSERT_TRUE(s) << s.error().message();
	EXPECT_EQ(s->width, 360);
	EXPECT_EQ(s->height, 288);
	// Progressive JPEG (SOF2) too.
	ASSERT_TRUE(cv::imencode(".jpg", cv::Mat(7, 9, CV_8UC3, cv::Scalar(0)), jpeg,
	                         { cv::IMWRITE_JPEG_PROGRESSIVE, 1 }));
	s = jpegFrameSize(jpeg);
	ASSERT_TRUE(s);
	EXPECT_EQ(s->width, 9);
	EXPECT_EQ(s->height, 7);
}

TEST(JpegHeader, RejectsNonJpegAndCutData)
{
	std::vector<uint8_t> jpeg;
	ASSERT_TRUE(cv::imencode(".jpg", cv::Mat(16, 16, CV_8UC3, cv::Scalar(0)), jpeg));
	// Cut before the frame header (after the APP0 segment).
	std::vector<uint8_t> cut(jpeg.begin(), jpeg.begin() + 22);
	EXPECT_FALSE(jpegFrameSize(cut));
	std::vector<uint8_t> png;
	ASSERT_TRUE(cv::imencode(".png", cv::Mat(16, 16, CV_8UC3, cv::Scalar(0)), png));
	EXPECT_FALSE(jpegFrameSize(png));
	EXPECT_FALSE(jpegFrameSize({}));
}

} // namespace
} // namespace th
