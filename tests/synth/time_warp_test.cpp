#include <gtest/gtest.h>

#include "synth/time_warp.h"

namespace th {
namespace {

TEST(TimeWarp, MapsTheTargetIntervalOntoTheSourceEndToEnd)
{
	Result<TimeWarp> w = TimeWarp::create(1.0, 1.2, 3.0, 3.1);
	ASSERT_TRUE(w.ok());
	EXPECT_DOUBLE_EQ(w->source(1.0), 3.0);
	EXPECT_DOUBLE_EQ(w->source(1.1), 3.05);
	EXPECT_DOUBLE_EQ(w->source(1.2), 3.1);
	EXPECT_NEAR(w->rate(), 0.5, 1e-12);
	// Stretching works the same way.
	Result<TimeWarp> s = TimeWarp::create(0.0, 0.1, 2.0, 2.3);
	ASSERT_TRUE(s.ok());
	EXPECT_NEAR(s->source(0.05), 2.15, 1e-12);
}

TEST(TimeWarp, RejectsEmptyOrBackwardIntervals)
{
	EXPECT_FALSE(TimeWarp::create(1.0, 1.0, 0.0, 1.0).ok());
	EXPECT_FALSE(TimeWarp::create(1.0, 2.0, 1.0, 0.5).ok());
	EXPECT_FALSE(TimeWarp::create(0.0, 1.0 / 0.0, 0.0, 1.0).ok());
	Result<TimeWarp> w = TimeWarp::create(2.0, 1.0, 0.0, 1.0);
	ASSERT_FALSE(w.ok());
	EXPECT_EQ(w.error().code(), ErrorCode::InvalidArgument);
}

TEST(FramesIn, TakesTheFramesWhoseTimesFallInTheHalfOpenInterval)
{
	// Frame f at f / 25: [0.1, 0.2) holds frames 3 (0.12), 4 (0.16); 0.2 is frame 5.
	FrameRange r = framesIn(0.1, 0.2, 25.0);
	EXPECT_EQ(r.first, 3);
	EXPECT_EQ(r.last, 5);
	// Boundaries on frames, computed in floating point (0.28 = 7 / 25).
	r = framesIn(0.04 * 3, 0.04 * 7, 25.0);
	EXPECT_EQ(r.first, 3);
	EXPECT_EQ(r.last, 7);
	// A phone shorter than a frame may hold none.
	EXPECT_EQ(framesIn(0.121, 0.159, 25.0).count(), 0);
	// Consecutive intervals share no frame and miss none.
	EXPECT_EQ(framesIn(0.0, 0.13, 25.0).last, framesIn(0.13, 0.5, 25.0).first);
	EXPECT_EQ(framesFor(1.0, 25.0), 25);
	EXPECT_EQ(framesFor(1.001, 25.0), 26);
	EXPECT_EQ(framesFor(0.0, 25.0), 0);
}

} // namespace
} // namespace th
