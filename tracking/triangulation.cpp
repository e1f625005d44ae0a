#include "tracking/triangulation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <opencv2/imgproc.hpp>

namespace th {

namespace {

double signedArea(const ShapeVector &s, int a, int b, int c)
{
	return (s[2 * b] - s[2 * a]) * (s[2 * c + 1] - s[2 * a + 1]) -
	       (s[2 * b + 1] - s[2 * a + 1]) * (s[2 * c] - s[2 * a]);
}

// The hull vertices in order, and each boundary edge of the mesh that skips
// some of them closed with a fan from its start. Only gaps bounded by hull
// vertices alone are mended: Subdiv2D's missing triangles are Delaunay
// triangles, whose circumcircles hold no other point, so no point lies inside
// a gap.
void mendGaps(const ShapeVector &shape, std::vector<Triangulation::Triangle> &tris)
{
	const int n = static_cast<int>(shape.size() / 2);
	std::vector<cv::Point2f> points(static_cast<size_t>(n));
	for (int i = 0; i < n; ++i)
		points[static_cast<size_t>(i)] = { static_cast<float>(shape[2 * i]),
			                           static_cast<float>(shape[2 * i + 1]) };
	std::vector<int> hull;
	cv::convexHull(points, hull, false, false);
	const int k = static_cast<int>(hull.size());
	if (k < 3)
		return;
	// Orient the hull and every triangle the same way (positive signedArea).
	double area = 0;
	for (int i = 1; i + 1 < k; ++i)
		area += signedArea(shape, hull[0], hull[static_cast<size_t>(i)],
		                   hull[static_cast<size_t>(i + 1)]);
	if (area < 0)
		std::reverse(hull.begin(), hull.end());
	std::vector<int> hullPos(static_cast<size_t>(n), -1);
	for (int i = 0; i < k; ++i)
		hullPos[static_cast<size_t>(hull[static_cast<size_t>(i)])] = i;
	std::set<std::pair<int, int>> edges;
	for (const Triangulation::Triangle &t : tris) {
		const bool positive = signedArea(shape, t[0], t[1], t[2]) >= 0;
		const Triangulation::Triangle o =
		        positive ? t : Triangulation::Triangle{ t[0], t[2], t[1] };
		for (size_t e = 0; e < 3; ++e)
			edges.insert({ o[e], o[(e + 1) % 3] });
	}
	// On a positively oriented mesh the boundary runs the way the hull does.
	for (const auto &[u, v] : edges) {
		if (edges.count({ v, u }))
			continue;
		const int i = hullPos[static_cast<size_t>(u)], j = hullPos[static_cast<size_t>(v)];
		if (i < 0 || j < 0 || j == (i + 1) % k)
			continue;
		for (int m = (i + 1) % k; m != j; m = (m + 1) % k)
			tris.push_back({ u, hull[static_cast<size_t>(m)],
			                 hull[static_cast<size_t>((m + 1) % k)] });
	}
}

} // namespace

Result<Triangulation> Triangulation::delaunay(const ShapeVector &shape, HullGaps gaps)
{
	const int n = static_cast<int>(shape.size() / 2);
	if (n < 3)
		return Error{ ErrorCode::InvalidArgument,
			      "a triangulation needs at least 3 points" };
	double minX = shape[0], maxX = shape[0], minY = shape[1], maxY = shape[1];
	for (int i = 0; i < n; ++i) {
		minX = std::min(minX, shape[2 * i]);
		maxX = std::max(maxX, shape[2 * i]);
		minY = std::min(minY, shape[2 * i + 1]);
		maxY = std::max(maxY, shape[2 * i + 1]);
	}
	// Subdiv2D works in float and an int rectangle of 21 extents: a shape that
	// spans more than a face in any image could is refused before it throws.
	constexpr double kMaxExtent = 100000;
	if (!shape.allFinite() || maxX - minX > kMaxExtent || maxY - minY > kMaxExtent)
		return Error{ ErrorCode::InvalidArgument,
			      "the shape is not finite or spans more than 100000 pixels" };
	// Subdiv2D starts from a triangle of outer vertices about three rect sizes out,
	// and we drop the triangles that touch them. A thin triangle on the hull (nearly
	// collinear jaw or brow points) has a circumcircle large enough to hold an outer
	// vertex, so it never forms and the mesh misses a sliver of the hull. A rect ten
	// extents out (instead of a tenth) shrinks the worst missing area about 40-fold,
	// to ~0.1% of the bounding box over random point sets of 10 to 1000 pixels;
	// HullGaps::Mend adds the missing hull triangles and closes it completely.
	const double margin = 1 + 10 * std::max(maxX - minX, maxY - minY);
	cv::Subdiv2D subdiv(cv::Rect(static_cast<int>(std::floor(minX - margin)),
	                             static_cast<int>(std::floor(minY - margin)),
	                             static_cast<int>(std::ceil(maxX - minX + 2 * margin)),
	                             static_cast<int>(std::ceil(maxY - minY + 2 * margin))));
	// Subdiv2D numbers vertices in insertion order after its 4 outer vertices;
	// map back by position to be safe with duplicate points.
	std::map<std::pair<float, float>, int> index;
	for (int i = 0; i < n; ++i) {
		cv::Point2f p(static_cast<float>(shape[2 * i]),
		              static_cast<float>(shape[2 * i + 1]));
		if (!index.emplace(std::make_pair(p.x, p.y), i).second)
			return Error{ ErrorCode::InvalidArgument,
				      "points " + std::to_string(index[{ p.x, p.y }]) + " and " +
				              std::to_string(i) + " coincide" };
		subdiv.insert(p);
	}
	std::vector<cv::Vec6f> list;
	subdiv.getTriangleList(list);
	std::vector<Triangle> tris;
	for (const cv::Vec6f &t : list) {
		Triangle tri{};
		bool inside = true;
		for (int k = 0; k < 3 && inside; ++k) {
			auto it = index.find({ t[2 * k], t[2 * k + 1] });
			if (it == index.end())
				inside = false; // touches Subdiv2D's outer vertices
			else
				tri[static_cast<size_t>(k)] = it->second;
		}
		if (inside)
			tris.push_back(tri);
	}
	if (gaps == HullGaps::Mend)
		mendGaps(shape, tris);
	// A canonical order, so that the same shape gives the same mesh everywhere.
	for (Triangle &t : tris)
		std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
	std::sort(tris.begin(), tris.end());
	return fromTriangles(std::move(tris), n);
}

void Triangulation::mendHullGaps(const ShapeVector &shape)
{
	mendGaps(shape, triangles_);
}

Result<Triangulation> Triangulation::fromTriangles(std::vector<Triangle> triangles, int numPoints)
{
	if (triangles.empty())
		return Error{ ErrorCode::InvalidArgument, "the triangulation has no triangles" };
	std::set<Triangle> seen;
	for (const Triangle &t : triangles) {
		for (int v : t)
			if (v < 0 || v >= numPoints)
				return Error{ ErrorCode::InvalidArgument,
					      "a triangle names point " + std::to_string(v) +
					              " of " + std::to_string(numPoints) };
		if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
			return Error{ ErrorCode::InvalidArgument, "a triangle repeats a point" };
		Triangle key = t;
		std::sort(key.begin(), key.end());
		if (!seen.insert(key).second)
			return Error{ ErrorCode::InvalidArgument, "a triangle appears twice" };
	}
	Triangulation tr;
	tr.triangles_ = std::move(triangles);
	return tr;
}

} // namespace th
