// The closure measure of eval synth: the inner lips' aperture, and its smallest
// value over each /p b m/ with half a frame either side.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "synth/lip_closure.h"
#include "synthesis_fixture.h"

namespace th {
namespace {

// 68 points at the origin but the inner lips: the upper ones (61-63) at y = 0,
// the lower ones (65-67) `gap` below them.
std::vector<double> mouth(double gap)
{
	std::vector<double> xy(136, 0.0);
	for (int i = 61; i <= 63; ++i)
		xy[2 * i] = i;
	for (int i = 65; i <= 67; ++i) {
		xy[2 * i] = 128 - i; // 65 faces 63, 66 faces 62, 67 faces 61
		xy[2 * i + 1] = gap;
	}
	return xy;
}

TEST(LipClosure, ApertureIsTheMeanDistanceOfTheFacingInnerLipPoints)
{
	EXPECT_DOUBLE_EQ(innerLipAperture(mouth(0)), 0.0);
	EXPECT_DOUBLE_EQ(innerLipAperture(mouth(3.5)), 3.5);
	// One pair apart sideways too: sqrt(3^2 + 4^2) = 5 for it, 4 for the others.
	std::vector<double> xy = mouth(4);
	xy[2 * 67] += 3;
	EXPECT_DOUBLE_EQ(innerLipAperture(xy), 13.0 / 3.0);
	// Another markup has no inner lips to measure.
	EXPECT_TRUE(std::isnan(innerLipAperture(std::vector<double>(44, 0.0))));
}

TEST(LipClosure, EachBilabialTakesItsSmallestApertureWithHalfAFrameEitherSide)
{
	// Frames at 0, 0.04, ... 0.36 s (25 fps).
	std::vector<double> aperture = { 5, 4, 3, 2, 1, 2, 3, 0.5, 3, 4 };
	const std::vector<Label> labels = test::labels({ { "sil", 0.1 },
	                                                 { "m", 0.08 },   // 0.10-0.18
	                                                 { "aa", 0.09 },  // 0.18-0.27
	                                                 { "p", 0.02 },   // 0.27-0.29
	                                                 { "iy", 0.11 },  // 0.29-0.40
	                                                 { "b", 0.2 } }); // past the end
	const std::vector<double> m = bilabialMinimumApertures(labels, aperture, 25.0);
	ASSERT_EQ(m.size(), 3u);
	// /m/ from 0.08 to 0.20 s: frames 2-5, the least at frame 4.
	EXPECT_DOUBLE_EQ(m[0], 1.0);
	// /p/, shorter than a frame, between frames 6 and 7: 0.25-0.31 s takes frame 7.
	EXPECT_DOUBLE_EQ(m[1], 0.5);
	// /b/ begins after the last frame.
	EXPECT_TRUE(std::isnan(m[2]));
	// Frames without a value are skipped; none left is NaN.
	aperture[7] = std::nan("");
	EXPECT_TRUE(std::isnan(bilabialMinimumApertures(labels, aperture, 25.0)[1]));
	aperture[4] = std::nan("");
	EXPECT_DOUBLE_EQ(bilabialMinimumApertures(labels, aperture, 25.0)[0], 2.0);
}

} // namespace
} // namespace th
