// pyramidDown is cv::pyrDown without the allocation: the same values (up to
// float rounding) at even and odd sizes, down to one pixel, and no new buffer
// for a second frame of the same size.

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "tracking/image_pyramid.h"

namespace th {
namespace {

TEST(ImagePyramid, EqualsOpenCvsPyrDownAtEvenAndOddSizes)
{
	cv::RNG rng(7);
	for (const cv::Size size : { cv::Size(64, 48), cv::Size(63, 47), cv::Size(5, 3),
	                             cv::Size(2, 2), cv::Size(1, 1), cv::Size(7, 1) }) {
		cv::Mat src(size, CV_32F);
		rng.fill(src, cv::RNG::UNIFORM, 0.0, 255.0);
		cv::Mat ours, rows, theirs;
		pyramidDown(src, ours, rows);
		cv::pyrDown(src, theirs);
		ASSERT_EQ(ours.size(), theirs.size()) << size;
		EXPECT_LT(cv::norm(ours, theirs, cv::NORM_INF), 1e-3) << size;
	}
}

TEST(ImagePyramid, ReusesItsBuffersForTheSameSize)
{
	cv::Mat src(48, 64, CV_32F, cv::Scalar(10)), dst, rows;
	pyramidDown(src, dst, rows);
	const uchar *d = dst.data, *r = rows.data;
	src.setTo(20);
	pyramidDown(src, dst, rows);
	EXPECT_EQ(dst.data, d);
	EXPECT_EQ(rows.data, r);
	EXPECT_FLOAT_EQ(dst.at<float>(3, 4), 20.0f);
}

} // namespace
} // namespace th
