#pragma once

// The triangle mesh over a shape's landmarks that the piecewise affine warp uses:
// Delaunay on the mean shape by default, or supplied by the caller.

#include <array>
#include <vector>

#include "platform/error.h"
#include "tracking/similarity_transform.h"

namespace th {

class Triangulation
{
public:
	using Triangle = std::array<int, 3>;

	Triangulation() = default;

	// Delaunay triangulation of the points of `shape` (OpenCV's Subdiv2D).
	static Result<Triangulation> delaunay(const ShapeVector &shape);
	// Checks indices against `numPoints`, drops nothing; rejects degenerate triangles.
	static Result<Triangulation> fromTriangles(std::vector<Triangle> triangles, int numPoints);

	const std::vector<Triangle> &triangles() const { return triangles_; }
	size_t size() const { return triangles_.size(); }

private:
	std::vector<Triangle> triangles_;
};

} // namespace th
