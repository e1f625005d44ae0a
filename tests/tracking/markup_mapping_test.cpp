// The mapping from a landmark predictor's markup to a model's: learned by least
// squares, applied under any similarity, stored in the model file.

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tracking/markup_mapping.h"

namespace th {
namespace {

// A source face of 12 points that changes shape and pose frame to frame, and a
// target markup whose points are fixed affine combinations of source points
// (a midpoint, a point a third of the way to a neighbour, a source point itself).
struct Faces {
	std::vector<ShapeVector> source, target;
};

ShapeVector targetOf(const ShapeVector &s)
{
	auto p = [&](int j) { return Eigen::Vector2d(s[2 * j], s[2 * j + 1]); };
	const Eigen::Vector2d t[3] = { 0.5 * (p(0) + p(1)), (2 * p(4) + p(5)) / 3.0, p(9) };
	ShapeVector out(6);
	for (int i = 0; i < 3; ++i)
		out.segment<2>(2 * i) = t[i];
	return out;
}

Faces makeFaces(int frames, unsigned seed)
{
	std::mt19937 rng(seed);
	std::normal_distribution<double> n(0, 1);
	Faces f;
	for (int k = 0; k < frames; ++k) {
		ShapeVector s(24);
		for (int j = 0; j < 12; ++j) {
			const double a = 2 * M_PI * j / 12;
			s[2 * j] = std::cos(a) + 0.08 * n(rng);
			s[2 * j + 1] = std::sin(a) + 0.08 * n(rng);
		}
		const SimilarityTransform pose = SimilarityTransform::fromScaleAngle(
		        40 + 5 * n(rng), 0.2 * n(rng), 100 + 10 * n(rng), 90 + 10 * n(rng));
		ShapeVector posed(24);
		pose.apply(s.data(), posed.data(), 12);
		f.source.push_back(posed);
		f.target.push_back(targetOf(posed));
	}
	return f;
}

double worstPointError(const ShapeVector &a, const ShapeVector &b)
{
	double worst = 0;
	for (Eigen::Index i = 0; i < a.size() / 2; ++i)
		worst = std::max(worst,
		                 std::hypot(a[2 * i] - b[2 * i], a[2 * i + 1] - b[2 * i + 1]));
	return worst;
}

TEST(MarkupMapping, LearnsAffineCombinationsAndPlacesUnseenFaces)
{
	const Faces train = makeFaces(20, 1), test = makeFaces(10, 2);
	Result<MarkupMapping> m = MarkupMapping::learn(train.source, train.target);
	ASSERT_TRUE(m) << m.error().message();
	EXPECT_EQ(m->sourcePoints(), 12);
	EXPECT_EQ(m->targetPoints(), 3);
	EXPECT_EQ(m->frames(), 20);
	for (size_t k = 0; k < test.source.size(); ++k)
		EXPECT_LT(worstPointError(m->apply(test.source[k]), test.target[k]), 0.05) << k;
	// A shape of the wrong size places nothing.
	EXPECT_EQ(m->apply(ShapeVector::Zero(10)).size(), 0);
}

TEST(MarkupMapping, RefusesMismatchedFrames)
{
	const Faces f = makeFaces(5, 3);
	EXPECT_FALSE(MarkupMapping::learn(f.source, { f.target.begin(), f.target.end() - 1 }));
	EXPECT_FALSE(MarkupMapping::learn({ f.source.begin(), f.source.begin() + 2 },
	                                  { f.target.begin(), f.target.begin() + 2 }));
	std::vector<ShapeVector> odd = f.source;
	odd[3] = ShapeVector::Zero(20);
	const Result<MarkupMapping> bad = MarkupMapping::learn(odd, f.target);
	ASSERT_FALSE(bad);
	EXPECT_NE(bad.error().message().find("frame 3"), std::string::npos);
}

TEST(MarkupMapping, RoundTripsThroughJsonAndRefusesDamage)
{
	const Faces f = makeFaces(12, 4);
	const MarkupMapping m = *MarkupMapping::learn(f.source, f.target);
	const nlohmann::json j = m.toJson();
	Result<MarkupMapping> back = MarkupMapping::fromJson(nlohmann::json::parse(j.dump()));
	ASSERT_TRUE(back) << back.error().message();
	EXPECT_EQ(back->toJson(), j);
	EXPECT_EQ(back->apply(f.source[0]), m.apply(f.source[0]));

	nlohmann::json index = j;
	index["points"][1][2] = 12;
	EXPECT_FALSE(MarkupMapping::fromJson(index));
	nlohmann::json sum = j;
	sum["weights"][0][0] = sum["weights"][0][0].get<double>() + 0.5;
	const Result<MarkupMapping> bad = MarkupMapping::fromJson(sum);
	ASSERT_FALSE(bad);
	EXPECT_NE(bad.error().message().find("sum to 1"), std::string::npos);
	nlohmann::json missing = j;
	missing.erase("weights");
	EXPECT_FALSE(MarkupMapping::fromJson(missing));
	nlohmann::json shortRow = j;
	shortRow["points"][0].erase(0);
	EXPECT_FALSE(MarkupMapping::fromJson(shortRow));
	EXPECT_FALSE(MarkupMapping::fromJson(nlohmann::json::array()));
	// Numbers a file may hold that no mapping has: an index past 2^32 that
	// would wrap to a valid one, a fractional index, a frame count of the
	// wrong type, weights huge but summing to 1.
	nlohmann::json wrap = j;
	wrap["points"][0][0] = 4294967296LL + 3;
	EXPECT_FALSE(MarkupMapping::fromJson(wrap));
	nlohmann::json fraction = j;
	fraction["points"][0][0] = 1.5;
	EXPECT_FALSE(MarkupMapping::fromJson(fraction));
	nlohmann::json frames = j;
	frames["frames"] = "twelve";
	EXPECT_FALSE(MarkupMapping::fromJson(frames));
	nlohmann::json huge = j;
	huge["weights"][0] = { 1e200, -1e200, 1, 0 };
	EXPECT_FALSE(MarkupMapping::fromJson(huge));
	nlohmann::json sources = j;
	sources["source_points"] = 4294967296LL + 12;
	EXPECT_FALSE(MarkupMapping::fromJson(sources));
}

} // namespace
} // namespace th
