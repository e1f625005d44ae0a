#include <gtest/gtest.h>

#include "tracking/framing_check.h"

namespace th {
namespace {

const cv::Size kFrame(640, 480);

FaceBox box(double x, double y, double w, double h)
{
	return FaceBox{ x, y, w, h, 1.0 };
}

TEST(FramingCheck, AFaceWellInsideGivesNoWarning)
{
	EXPECT_EQ(framingWarning({ box(100, 80, 400, 320) }, kFrame), "");
}

TEST(FramingCheck, NoFaceIsSaid)
{
	EXPECT_EQ(framingWarning({}, kFrame), "no face in the frame");
}

TEST(FramingCheck, EachEdgeIsNamed)
{
	EXPECT_EQ(framingWarning({ box(2, 80, 300, 300) }, kFrame),
	          "the face is at the left edge of the frame");
	EXPECT_EQ(framingWarning({ box(400, 80, 238, 300) }, kFrame),
	          "the face is at the right edge of the frame");
	EXPECT_EQ(framingWarning({ box(100, 0, 300, 300) }, kFrame),
	          "the face is at the top edge of the frame");
	EXPECT_EQ(framingWarning({ box(-10, 200, 300, 290) }, kFrame),
	          "the face is at the left and bottom edge of the frame");
}

TEST(FramingCheck, TheBestBoxDecides)
{
	// The detector's best box is inside; a weaker one at the edge is ignored.
	EXPECT_EQ(framingWarning({ box(100, 80, 400, 320), box(0, 0, 50, 50) }, kFrame), "");
}

TEST(FramingCheck, TheMarginIsAnOption)
{
	FramingOptions o;
	o.edgeMargin = 0.2; // 128 px of 640
	EXPECT_EQ(framingWarning({ box(100, 120, 420, 240) }, kFrame, o),
	          "the face is at the left and right edge of the frame");
}

} // namespace
} // namespace th
