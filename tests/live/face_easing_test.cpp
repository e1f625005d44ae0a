#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "live/face_easing.h"

namespace th {
namespace {

constexpr double kFps = 25.0;
const std::vector<double> kNeutral{ 0.0, 1.0 };
const std::vector<double> kLive{ 2.0, -1.0 };

TEST(FaceEasing, StartsNeutralAndEasesToTheFoundFace)
{
	FaceEasing e(kNeutral, { .easeOutSeconds = 0.5, .easeInSeconds = 0.2 });
	std::vector<double> v = kLive;
	ASSERT_TRUE(e.update(v, true, 0.0));
	EXPECT_EQ(v, kNeutral) << "the first frame is still neutral";
	double previous = v[0];
	for (int n = 1; n <= 5; ++n) {
		v = kLive;
		e.update(v, true, n / kFps);
		EXPECT_GT(v[0], previous);
		previous = v[0];
	}
	EXPECT_DOUBLE_EQ(e.weight(), 1.0); // 0.2 s at 25 fps is 5 frames
	EXPECT_EQ(v, kLive);
}

TEST(FaceEasing, ALostFaceHoldsThenEasesToNeutral)
{
	FaceEasing e(kNeutral, { .easeOutSeconds = 0.4, .easeInSeconds = 0.0 });
	std::vector<double> v = kLive;
	e.update(v, true, 0.0);
	EXPECT_EQ(v, kLive) << "an ease-in of zero is at once";
	double previous = v[0];
	// Lost for 10 frames (0.4 s): what the tracker says meanwhile is ignored.
	for (int n = 1; n <= 10; ++n) {
		v = { 100.0, 100.0 };
		e.update(v, false, n / kFps);
		EXPECT_LT(v[0], previous);
		EXPECT_LT(std::abs(v[0] - previous), 0.35) << "no jump";
		previous = v[0];
	}
	EXPECT_DOUBLE_EQ(e.weight(), 0.0);
	EXPECT_EQ(v, kNeutral);
}

TEST(FaceEasing, FoundAgainMidwayEasesBackWithoutAJump)
{
	FaceEasing e(kNeutral, { .easeOutSeconds = 0.4, .easeInSeconds = 0.4 });
	std::vector<double> v = kLive;
	for (int n = 0; n <= 10; ++n) {
		v = kLive;
		e.update(v, true, n / kFps);
	}
	EXPECT_EQ(v, kLive);
	double previous = v[0];
	int frame = 11;
	for (; frame <= 15; ++frame) { // lost for 5 frames: half way to neutral
		v = kLive;
		e.update(v, false, frame / kFps);
		previous = v[0];
	}
	EXPECT_NEAR(e.weight(), 0.5, 1e-9);
	for (; frame <= 20; ++frame) {
		v = kLive;
		e.update(v, true, frame / kFps);
		EXPECT_GT(v[0], previous);
		EXPECT_LT(v[0] - previous, 0.35);
		previous = v[0];
	}
	EXPECT_EQ(v, kLive);
}

TEST(FaceEasing, WrongSizeAndRepeatedTime)
{
	FaceEasing e(kNeutral);
	std::vector<double> wrong{ 5.0 };
	EXPECT_FALSE(e.update(wrong, true, 0.0));
	EXPECT_EQ(wrong[0], 5.0);
	std::vector<double> v = kLive;
	e.update(v, true, 1.0);
	v = kLive;
	e.update(v, true, 1.0); // no time passed: no easing step
	EXPECT_EQ(e.weight(), 0.0);
	v = kLive;
	e.update(v, true, 0.5); // time going back counts as none
	EXPECT_EQ(e.weight(), 0.0);
}

} // namespace
} // namespace th
