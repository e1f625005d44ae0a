#include <gtest/gtest.h>

#include "synth/speech/alignment_error.h"

namespace th {
namespace {

// Labels from "name end_ms" pairs, each starting where the previous ends.
std::vector<Label> labels(std::initializer_list<std::pair<const char *, int>> spec)
{
	std::vector<Label> out;
	int64_t start = 0;
	for (auto [name, endMs] : spec) {
		out.push_back({ start, int64_t{ endMs } * 10'000, name });
		start = out.back().end;
	}
	return out;
}

TEST(AlignmentErrorTest, IdenticalLabelsHaveNoError)
{
	const std::vector<Label> a = labels(
	        { { "sil", 50 }, { "b", 100 }, { "ah", 200 }, { "t", 260 }, { "sil", 300 } });
	const BoundaryComparison c = compareBoundaries(a, a);
	EXPECT_TRUE(c.samePhones);
	EXPECT_EQ(c.truthPhones, 3);
	EXPECT_EQ(c.matchedPhones, 3);
	// Three starts and the end of t (before the pause).
	ASSERT_EQ(c.offsets.size(), 4u);
	const BoundaryStats s = boundaryStats(c.offsets);
	EXPECT_EQ(s.meanMs, 0);
	EXPECT_EQ(s.within20, 1);
}

TEST(AlignmentErrorTest, MeasuresShiftedBoundariesAndSignedBias)
{
	const std::vector<Label> truth = labels(
	        { { "sil", 50 }, { "b", 100 }, { "ah", 200 }, { "t", 260 }, { "sil", 300 } });
	// b starts 10 ms late, ah 30 ms early, t 15 ms late and ends on time.
	const std::vector<Label> h =
	        labels({ { "sil", 60 }, { "b", 70 }, { "ah", 215 }, { "t", 260 }, { "sil", 300 } });
	const BoundaryComparison c = compareBoundaries(truth, h);
	ASSERT_EQ(c.offsets.size(), 4u);
	EXPECT_NEAR(c.offsets[0].seconds, 0.010, 1e-9);  // b start
	EXPECT_NEAR(c.offsets[1].seconds, -0.030, 1e-9); // ah start
	EXPECT_NEAR(c.offsets[2].seconds, 0.015, 1e-9);  // t start
	EXPECT_NEAR(c.offsets[3].seconds, 0.0, 1e-9);    // t end
	EXPECT_TRUE(c.offsets[3].end);
	EXPECT_EQ(c.offsets[2].phone, "t");
	const BoundaryStats s = boundaryStats(c.offsets);
	EXPECT_NEAR(s.meanMs, 13.75, 1e-6);
	EXPECT_NEAR(s.biasMs, -1.25, 1e-6);
	EXPECT_NEAR(s.medianMs, 12.5, 1e-6);
	EXPECT_NEAR(s.within20, 0.75, 1e-12);
	EXPECT_NEAR(s.within50, 1.0, 1e-12);
	EXPECT_NEAR(s.maxMs, 30.0, 1e-6);
}

// A substituted or missing phone is left out; the rest still pair up, and a
// pause the hypothesis inserts changes nothing but the boundaries around it.
TEST(AlignmentErrorTest, PairsAroundSubstitutionsAndPauses)
{
	const std::vector<Label> truth =
	        labels({ { "y", 50 }, { "ow", 150 }, { "g", 200 }, { "er", 300 }, { "r", 400 } });
	const std::vector<Label> hyp =
	        labels({ { "y", 50 }, { "ow", 150 }, { "sil", 170 }, { "g", 200 }, { "ah", 300 } });
	const BoundaryComparison c = compareBoundaries(truth, hyp);
	EXPECT_FALSE(c.samePhones);
	EXPECT_EQ(c.truthPhones, 5);
	EXPECT_EQ(c.hypothesisPhones, 4);
	EXPECT_EQ(c.matchedPhones, 3); // y ow g
	ASSERT_EQ(c.offsets.size(), 3u);
	EXPECT_NEAR(c.offsets[2].seconds, 0.170 - 0.150, 1e-9); // g starts after the pause
}

TEST(AlignmentErrorTest, EmptyInputs)
{
	const BoundaryComparison c = compareBoundaries({}, {});
	EXPECT_TRUE(c.samePhones);
	EXPECT_TRUE(c.offsets.empty());
	EXPECT_EQ(boundaryStats(c.offsets).count, 0u);
}

} // namespace
} // namespace th
