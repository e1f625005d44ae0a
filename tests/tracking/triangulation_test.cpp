#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "tracking/triangulation.h"

namespace th {
namespace {

using Tri = Triangulation::Triangle;

std::set<Tri> sortedSet(const Triangulation &t)
{
	std::set<Tri> s;
	for (Tri tri : t.triangles()) {
		std::sort(tri.begin(), tri.end());
		s.insert(tri);
	}
	return s;
}

ShapeVector points(std::initializer_list<double> xy)
{
	ShapeVector s(static_cast<Eigen::Index>(xy.size()));
	Eigen::Index i = 0;
	for (double v : xy)
		s[i++] = v;
	return s;
}

TEST(Triangulation, SquareWithCentre)
{
	Result<Triangulation> t =
	        Triangulation::delaunay(points({ 0, 0, 10, 0, 10, 10, 0, 10, 5, 5 }));
	ASSERT_TRUE(t) << t.error().message();
	EXPECT_EQ(sortedSet(*t),
	          (std::set<Tri>{ { 0, 1, 4 }, { 1, 2, 4 }, { 2, 3, 4 }, { 0, 3, 4 } }));
}

TEST(Triangulation, PicksTheDelaunayDiagonal)
{
	// D = (11, 11) lies outside the circumcircle of ABC (centre (5, 5), radius 7.07),
	// so the Delaunay diagonal is BC, not AD.
	Result<Triangulation> t = Triangulation::delaunay(points({ 0, 0, 10, 0, 0, 10, 11, 11 }));
	ASSERT_TRUE(t);
	EXPECT_EQ(sortedSet(*t), (std::set<Tri>{ { 0, 1, 2 }, { 1, 2, 3 } }));
}

TEST(Triangulation, EmptyCircumcirclesAndFullCover)
{
	const int n = 14;
	ShapeVector s(2 * n);
	for (int i = 0; i < n; ++i) {
		s[2 * i] = 50 + 40 * std::sin(1.3 * i + 0.2) + 3.7 * i;
		s[2 * i + 1] = 60 + 35 * std::cos(2.1 * i * i + 0.5);
	}
	Result<Triangulation> t = Triangulation::delaunay(s);
	ASSERT_TRUE(t) << t.error().message();

	std::vector<cv::Point2d> pts;
	std::vector<cv::Point2f> ptsf;
	for (int i = 0; i < n; ++i) {
		pts.emplace_back(s[2 * i], s[2 * i + 1]);
		ptsf.emplace_back(static_cast<float>(s[2 * i]), static_cast<float>(s[2 * i + 1]));
	}
	std::vector<cv::Point2f> hull;
	cv::convexHull(ptsf, hull);
	// Euler: a triangulation of n points with h on the hull has 2n - 2 - h triangles.
	EXPECT_EQ(static_cast<int>(t->size()), 2 * n - 2 - static_cast<int>(hull.size()));

	double area = 0;
	for (const Tri &tri : t->triangles()) {
		const cv::Point2d a = pts[static_cast<size_t>(tri[0])],
		                  b = pts[static_cast<size_t>(tri[1])],
		                  c = pts[static_cast<size_t>(tri[2])];
		const double cross = (b - a).cross(c - a);
		EXPECT_GT(std::abs(cross), 1e-6);
		area += std::abs(cross) / 2;
		// Delaunay: no other point strictly inside the circumcircle.
		for (int d = 0; d < n; ++d) {
			if (d == tri[0] || d == tri[1] || d == tri[2])
				continue;
			const cv::Point2d p = pts[static_cast<size_t>(d)];
			const cv::Point2d pa = a - p, pb = b - p, pc = c - p;
			const double det = (pa.dot(pa)) * pb.cross(pc) -
			                   (pb.dot(pb)) * pa.cross(pc) +
			                   (pc.dot(pc)) * pa.cross(pb);
			const double inside = cross > 0 ? det : -det;
			EXPECT_LT(inside, 1e-6 * std::abs(det) + 1e-3)
			        << "point " << d << " inside the circumcircle of " << tri[0] << " "
			        << tri[1] << " " << tri[2];
		}
	}
	EXPECT_NEAR(area, cv::contourArea(hull), 1e-5 * area);
}

double coveredArea(const ShapeVector &s, const Triangulation &t)
{
	double area = 0;
	for (const Tri &tri : t.triangles()) {
		const auto x = [&](int i) { return s[2 * i]; };
		const auto y = [&](int i) { return s[2 * i + 1]; };
		area += std::abs((x(tri[1]) - x(tri[0])) * (y(tri[2]) - y(tri[0])) -
		                 (y(tri[1]) - y(tri[0])) * (x(tri[2]) - x(tri[0]))) /
		        2;
	}
	return area;
}

// Subdiv2D can leave out thin triangles on the hull; mending puts back
// whatever hull triangles a mesh lacks, and changes nothing else.
TEST(Triangulation, MendingClosesTheHullsGaps)
{
	// A hexagon, fanned from vertex 0, without its first and last triangles.
	ShapeVector s(12);
	for (int i = 0; i < 6; ++i) {
		s[2 * i] = 50 + 40 * std::cos(std::numbers::pi * i / 3);
		s[2 * i + 1] = 50 + 40 * std::sin(std::numbers::pi * i / 3);
	}
	Result<Triangulation> gappy = Triangulation::fromTriangles({ { 0, 2, 3 }, { 0, 3, 4 } }, 6);
	ASSERT_TRUE(gappy);
	const double hexagon = 6 * std::sqrt(3.0) / 4 * 40 * 40;
	ASSERT_NEAR(coveredArea(s, *gappy), hexagon * 2 / 3, 1e-9 * hexagon);
	gappy->mendHullGaps(s);
	EXPECT_NEAR(coveredArea(s, *gappy), hexagon, 1e-9 * hexagon);
	EXPECT_EQ(sortedSet(*gappy),
	          (std::set<Tri>{ { 0, 1, 2 }, { 0, 2, 3 }, { 0, 3, 4 }, { 0, 4, 5 } }));
	// A full mesh is left as it is.
	const Triangulation before = *gappy;
	gappy->mendHullGaps(s);
	EXPECT_EQ(sortedSet(*gappy), sortedSet(before));
	const ShapeVector square = points({ 0, 0, 10, 0, 10, 10, 0, 10, 5, 5 });
	EXPECT_EQ(sortedSet(*Triangulation::delaunay(square)),
	          sortedSet(*Triangulation::delaunay(square, Triangulation::HullGaps::Mend)));
}

TEST(Triangulation, IsCanonical)
{
	// The same points in a shifted frame give the same triangles in the same order.
	const ShapeVector s = points({ 3, 1, 9, 2, 12, 8, 6, 12, 1, 7, 6, 6 });
	Result<Triangulation> a = Triangulation::delaunay(s);
	Result<Triangulation> b = Triangulation::delaunay(s.array() + 100.0);
	ASSERT_TRUE(a && b);
	EXPECT_EQ(a->triangles(), b->triangles());
	EXPECT_TRUE(std::is_sorted(a->triangles().begin(), a->triangles().end()));
	for (const Tri &t : a->triangles())
		EXPECT_EQ(*std::min_element(t.begin(), t.end()), t[0]);
}

TEST(Triangulation, RefusesDegeneratePointSets)
{
	EXPECT_FALSE(Triangulation::delaunay(points({ 0, 0, 1, 1 })));
	Result<Triangulation> dup = Triangulation::delaunay(points({ 0, 0, 5, 0, 0, 5, 5, 0 }));
	ASSERT_FALSE(dup);
	EXPECT_NE(dup.error().message().find("points 1 and 3 coincide"), std::string::npos)
	        << dup.error().message();
	// Spans OpenCV's Subdiv2D cannot hold (it threw on them), and non-finite points.
	for (double far : { 1e308, 2e5, -3e5 }) {
		Result<Triangulation> t = Triangulation::delaunay(points({ 0, 0, 5, 0, far, 5 }));
		ASSERT_FALSE(t) << far;
		EXPECT_NE(t.error().message().find("spans more than 100000 pixels"),
		          std::string::npos)
		        << t.error().message();
	}
	EXPECT_FALSE(Triangulation::delaunay(
	        points({ 0, 0, 5, 0, std::numeric_limits<double>::quiet_NaN(), 5 })));
	EXPECT_TRUE(Triangulation::delaunay(points({ 0, 0, 9e4, 0, 0, 9e4 })));
}

TEST(Triangulation, FromTrianglesChecksIndices)
{
	EXPECT_TRUE(Triangulation::fromTriangles({ { 0, 1, 2 }, { 1, 2, 3 } }, 4));
	Result<Triangulation> r = Triangulation::fromTriangles({ { 0, 1, 4 } }, 4);
	ASSERT_FALSE(r);
	EXPECT_EQ(r.error().code(), ErrorCode::InvalidArgument);
	EXPECT_NE(r.error().message().find("point 4 of 4"), std::string::npos)
	        << r.error().message();
	EXPECT_FALSE(Triangulation::fromTriangles({ { -1, 1, 2 } }, 4));
	EXPECT_FALSE(Triangulation::fromTriangles({ { 0, 1, 1 } }, 4));
	EXPECT_FALSE(Triangulation::fromTriangles({ { 0, 1, 2 }, { 2, 0, 1 } }, 4));
	EXPECT_FALSE(Triangulation::fromTriangles({}, 4));
}

} // namespace
} // namespace th
