// The ring the fitter's mesh adds outside the face's outline: where its points
// lie, that they follow the shape, and what is refused.

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "synthetic_face.h"
#include "tracking/fit_border.h"

namespace th {
namespace {

std::vector<cv::Point2f> points(const ShapeVector &s)
{
	std::vector<cv::Point2f> p;
	for (Eigen::Index i = 0; i < s.size() / 2; ++i)
		p.emplace_back(static_cast<float>(s[2 * i]), static_cast<float>(s[2 * i + 1]));
	return p;
}

TEST(FitBorder, RingsTheOutlineOutsideTheLandmarks)
{
	const ShapeVector s = test::faceLandmarks({});
	const int n = static_cast<int>(s.size() / 2);
	Result<FitBorder> b = FitBorder::around(s, 0.1);
	ASSERT_TRUE(b) << b.error().message();
	ASSERT_GE(b->outline().size(), 3u);
	EXPECT_EQ(b->meshPoints(n), n + static_cast<int>(b->outline().size()));

	const ShapeVector mesh = b->extended(s);
	ASSERT_EQ(mesh.size(), 2 * b->meshPoints(n));
	EXPECT_EQ(mesh.head(2 * n), s);
	std::vector<cv::Point2f> hull;
	cv::convexHull(points(s), hull);
	const Eigen::Vector2d c = shapeCentroid(s);
	for (size_t j = 0; j < b->outline().size(); ++j) {
		const int v = b->outline()[j];
		const Eigen::Vector2d at(s[2 * v], s[2 * v + 1]);
		const Eigen::Vector2d ring(mesh[2 * (n + static_cast<Eigen::Index>(j))],
		                           mesh[2 * (n + static_cast<Eigen::Index>(j)) + 1]);
		// Outside the landmarks' hull, a tenth further from the centroid than
		// its outline point, on the same ray.
		EXPECT_LT(cv::pointPolygonTest(hull,
		                               cv::Point2f(static_cast<float>(ring.x()),
		                                           static_cast<float>(ring.y())),
		                               false),
		          0)
		        << j;
		EXPECT_NEAR((ring - c).norm(), 1.1 * (at - c).norm(), 1e-9) << j;
		EXPECT_NEAR((ring - c).normalized().dot((at - c).normalized()), 1.0, 1e-12) << j;
	}
	// Every hull vertex is on the outline.
	for (const cv::Point2f &h : hull) {
		bool found = false;
		for (int v : b->outline())
			found = found || (std::abs(s[2 * v] - static_cast<double>(h.x)) < 1e-4 &&
			                  std::abs(s[2 * v + 1] - static_cast<double>(h.y)) < 1e-4);
		EXPECT_TRUE(found) << h;
	}
}

TEST(FitBorder, FollowsTheShapeLinearly)
{
	test::FaceParams p;
	const ShapeVector s = test::faceLandmarks(p);
	p.mouthOpen = 0.9;
	p.brow = 0.7;
	const ShapeVector d = test::faceLandmarks(p) - s;
	Result<FitBorder> b = FitBorder::around(s, 0.15);
	ASSERT_TRUE(b) << b.error().message();
	// A similarity of the shape moves its ring by the same similarity.
	const SimilarityTransform t{ 0.9, 0.3, 12, -7 };
	EXPECT_LT((b->extended(t.apply(s)) - t.apply(b->extended(s))).cwiseAbs().maxCoeff(), 1e-9);
	// A displacement extends by the same map, so shape modes can be extended.
	EXPECT_LT((b->extended(s + 2.5 * d) - b->extended(s) - 2.5 * b->extended(d))
	                  .cwiseAbs()
	                  .maxCoeff(),
	          1e-9);
	Eigen::MatrixXd cols(s.size(), 2);
	cols.col(0) = s;
	cols.col(1) = d;
	const Eigen::MatrixXd e = b->extendedColumns(cols);
	EXPECT_EQ(e.col(0), b->extended(s));
	EXPECT_EQ(e.col(1), b->extended(d));
	// No ring, no change.
	EXPECT_EQ(FitBorder().extended(s), s);
}

TEST(FitBorder, RefusesWhatIsNoRing)
{
	const ShapeVector s = test::faceLandmarks({});
	EXPECT_FALSE(FitBorder::around(s, 0));
	EXPECT_FALSE(FitBorder::around(s, 1.5));
	EXPECT_FALSE(FitBorder::around(s, std::nan("")));
	EXPECT_FALSE(FitBorder::around(ShapeVector::Zero(4), 0.1));
	EXPECT_TRUE(FitBorder::fromParts({ 0, 1, 2 }, 0.1, 3));
	EXPECT_FALSE(FitBorder::fromParts({ 0, 1 }, 0.1, 3));
	EXPECT_FALSE(FitBorder::fromParts({ 0, 1, 1 }, 0.1, 3));
	EXPECT_FALSE(FitBorder::fromParts({ 0, 1, 3 }, 0.1, 3));
	EXPECT_FALSE(FitBorder::fromParts({ -1, 1, 2 }, 0.1, 3));
	EXPECT_FALSE(FitBorder::fromParts({ 0, 1, 2 }, 0, 3));
}

} // namespace
} // namespace th
