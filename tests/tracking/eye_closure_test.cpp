// The eye-closure mode: which markups have iBUG 68 eyes, and the displacement
// that closes them.

#include <cmath>

#include <gtest/gtest.h>

#include "capture/corpus_layout.h"
#include "platform/landmarks_csv.h"
#include "tracking/eye_closure.h"

namespace th {
namespace {

ShapeVector fixtureShape()
{
	Result<LandmarkTable> t =
	        readLandmarksCsv(fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus" /
	                         corpus_file::kTakesDir / "s0001" / corpus_file::kLandmarks);
	EXPECT_TRUE(t) << t.error().message();
	if (!t)
		return {};
	return Eigen::Map<const ShapeVector>(t->row(0), 2 * t->numPoints);
}

TEST(EyeClosure, FindsIbugEyesOnTheFixturesFace)
{
	const ShapeVector s = fixtureShape();
	ASSERT_EQ(s.size(), 136);
	EXPECT_TRUE(hasIbug68Eyes(s));
	// A similarity of it too: the test is on the layout, not the size.
	EXPECT_TRUE(hasIbug68Eyes(0.01 * s));
}

TEST(EyeClosure, RefusesOtherMarkups)
{
	const ShapeVector s = fixtureShape();
	ASSERT_EQ(s.size(), 136);
	// Mirrored, the face's right eye is on the image's right.
	ShapeVector mirrored = s;
	for (int p = 0; p < 68; ++p)
		mirrored[2 * p] = -s[2 * p];
	EXPECT_FALSE(hasIbug68Eyes(mirrored));
	// Upside down, the brows are below the eyes.
	ShapeVector flipped = s;
	for (int p = 0; p < 68; ++p)
		flipped[2 * p + 1] = -s[2 * p + 1];
	EXPECT_FALSE(hasIbug68Eyes(flipped));
	// The points in another order (FGNET's markup has its eyes at 27-36 and
	// the nose at 37-47).
	ShapeVector shifted = s;
	for (int p = 0; p < 68; ++p) {
		shifted[2 * p] = s[2 * ((p + 9) % 68)];
		shifted[2 * p + 1] = s[2 * ((p + 9) % 68) + 1];
	}
	EXPECT_FALSE(hasIbug68Eyes(shifted));
	EXPECT_FALSE(hasIbug68Eyes(s.head(134)));
	EXPECT_FALSE(eyeClosure(mirrored));
}

TEST(EyeClosure, ClosesEachUpperLidOntoTheLowerAndMovesNothingElse)
{
	const ShapeVector s = fixtureShape();
	ASSERT_EQ(s.size(), 136);
	const std::optional<ShapeVector> d = eyeClosure(s);
	ASSERT_TRUE(d);
	const ShapeVector closed = s + *d;
	const int pairs[4][2] = { { 37, 41 }, { 38, 40 }, { 43, 47 }, { 44, 46 } };
	for (const auto &[upper, lower] : pairs) {
		// The lids meet.
		EXPECT_NEAR(closed[2 * upper], closed[2 * lower], 1e-9);
		EXPECT_NEAR(closed[2 * upper + 1], closed[2 * lower + 1], 1e-9);
		// kEyeLidsMeet of the way down from the upper lid.
		const double gap = s[2 * lower + 1] - s[2 * upper + 1];
		EXPECT_GT(gap, 0);
		EXPECT_NEAR(closed[2 * upper + 1] - s[2 * upper + 1], kEyeLidsMeet * gap, 1e-9);
	}
	int moved = 0;
	for (int p = 0; p < 68; ++p)
		if ((*d)[2 * p] != 0 || (*d)[2 * p + 1] != 0)
			++moved;
	EXPECT_EQ(moved, 8);
}

} // namespace
} // namespace th
