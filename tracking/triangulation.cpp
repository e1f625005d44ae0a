#include "tracking/triangulation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <opencv2/imgproc.hpp>

namespace th {

Result<Triangulation> Triangulation::delaunay(const ShapeVector &shape)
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
	// to ~0.1% of the bounding box over random point sets of 10 to 1000 pixels; only
	// adding the missing hull triangles by hand would close it completely.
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
	// A canonical order, so that the same shape gives the same mesh everywhere.
	for (Triangle &t : tris)
		std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
	std::sort(tris.begin(), tris.end());
	return fromTriangles(std::move(tris), n);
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
